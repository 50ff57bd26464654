from setuptools import find_packages, setup

package_name = "rps_tutor_sim"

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
    description="Simulated tutor, rules of the game, offline experiment harness.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "experiment = rps_tutor_sim.experiment:main",
            "rps-experiment = rps_tutor_sim.experiment:main",
            "render_hands = rps_tutor_sim.render_hands:main",
            "tutor = rps_tutor_sim.tutor_node:main",
            "sim_clock = rps_tutor_sim.sim_clock_node:main",
            "rps-render-hands = rps_tutor_sim.render_hands:main",
            "sweep = rps_tutor_sim.sweep:main",
            "rps-sweep = rps_tutor_sim.sweep:main",
            "rps-calibrate = rps_tutor_sim.calibrate:main",
        ],
    },
)
