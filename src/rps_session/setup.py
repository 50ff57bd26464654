from glob import glob

from setuptools import find_packages, setup

package_name = "rps_session"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="rps team",
    maintainer_email="rps@example.org",
    description="rosbag2 recording of rps sessions (MCAP, metadata version 9, written with rosbags).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "record = rps_session.record_node:main",
            "monitor = rps_session.monitor_node:main",
            "rps-session-summary = rps_session.summary:main",
            "rps-report = rps_session.report:main",
            "replay = rps_session.replay:main",
            "fault_relay = rps_session.fault_relay_node:main",
        ],
    },
)
