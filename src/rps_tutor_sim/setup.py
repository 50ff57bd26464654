from glob import glob

from setuptools import find_packages, setup

package_name = "rps_tutor_sim"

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
    description="The simulated person at the table: shows moves, judges answers, touches the forearms.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "render_hands = rps_tutor_sim.render_hands:main",
            "tutor = rps_tutor_sim.tutor_node:main",
            "sim_clock = rps_tutor_sim.sim_clock_node:main",
            "rps-render-hands = rps_tutor_sim.render_hands:main",
        ],
    },
)
