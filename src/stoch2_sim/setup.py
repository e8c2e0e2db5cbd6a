from setuptools import find_packages, setup

PACKAGE = "stoch2_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/urdf", ["urdf/stoch2.urdf"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Stoch 2 stack maintainers",
    maintainer_email="stoch2-maintainers@example.org",
    description="Stoch 2 description, PyBullet simulator and driver node.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["sim_node = stoch2_sim.sim_node:main"]},
)
