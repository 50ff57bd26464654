from setuptools import find_packages, setup

package_name = "rps_common"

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
    description="What every rps package shares: the topic contract, vocabulary, rules (Table I), node plumbing.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [],
    },
)
