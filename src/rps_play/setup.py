from setuptools import find_packages, setup

package_name = "rps_play"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["web/*"]},
    include_package_data=True,
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="rps team",
    maintainer_email="rps@example.org",
    description="The play page: a person plays and teaches the robot from a browser.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "play = rps_play.play_node:main",
        ],
    },
)
