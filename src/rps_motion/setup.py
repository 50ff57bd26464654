from glob import glob

from setuptools import find_packages, setup

package_name = "rps_motion"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="rps team",
    maintainer_email="rps@example.org",
    description="The game choreography (speech, arm and hand trajectories, face, joint states) and the voice.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "game_driver = rps_motion.game_driver_node:main",
            "speech = rps_motion.speech_node:main",
        ],
    },
)
