from setuptools import find_packages, setup

PACKAGE = "stoch2_policy"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    package_data={PACKAGE: [f"policies/{sub}*.{ext}" for sub in ("", "*/")
                            for ext in ("pt", "json", "csv", "png")]},
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Stoch 2 stack maintainers",
    maintainer_email="stoch2-maintainers@example.org",
    description="stoch2_policy of the Stoch 2 stack.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["policy_node = stoch2_policy.policy_node:main"]},
)
