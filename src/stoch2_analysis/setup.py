from setuptools import find_packages, setup

PACKAGE = "stoch2_analysis"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Stoch 2 stack maintainers",
    maintainer_email="stoch2-maintainers@example.org",
    description="stoch2_analysis of the Stoch 2 stack.",
    license="Apache-2.0",
    entry_points={"console_scripts": [
        "recorder_node = stoch2_analysis.recorder_node:main",
        "bringup = stoch2_analysis.bringup:main",
        "replay_node = stoch2_analysis.replay_node:main",
    ]},
)
