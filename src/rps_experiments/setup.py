from setuptools import find_packages, setup

package_name = "rps_experiments"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="rps team",
    maintainer_email="rps@example.org",
    description="The offline experiments: the paper's simulation (Fig. 6), parameter sweeps, calibration.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "experiment = rps_experiments.experiment:main",
            "rps-experiment = rps_experiments.experiment:main",
            "sweep = rps_experiments.sweep:main",
            "rps-sweep = rps_experiments.sweep:main",
            "rps-calibrate = rps_experiments.calibrate:main",
            "compare = rps_experiments.compare:main",
            "rps-compare = rps_experiments.compare:main",
        ],
    },
)
