from glob import glob

from setuptools import find_packages, setup

package_name = "rps_perception"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={
        package_name: ["models/*.npz", "models/*.json", "models/*.tflite", "models/MEDIAPIPE_LICENSE"],
    },
    include_package_data=True,
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="rps team",
    maintainer_email="rps@example.org",
    description="Gesture recognition (hand landmarks or skin colour, read by an ELM); gesture, camera, skin nodes.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "gesture = rps_perception.gesture_node:main",
            "camera = rps_perception.camera_node:main",
            "skin_reader = rps_perception.skin_reader_node:main",
            "rps-train-elm = rps_perception.train_elm:main",
            "rps-eval-gestures = rps_perception.eval_gestures:main",
            "rps-collect-gestures = rps_perception.collect_gestures:main",
        ],
    },
)
