"""Every package's package.xml declares what its code imports, so that ``rosdep install`` on a
stock Jazzy machine brings all of it (the venv's requirements.txt is the other way in)."""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from source_imports import imported_modules

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGES = sorted(p.parent.name for p in SRC.glob("*/package.xml"))

ROSDEP_KEY = {  # Python module -> the rosdep key that installs it
    "numpy": "python3-numpy",
    "cv2": "python3-opencv",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "yaml": "python3-yaml",
    "lz4": "python3-lz4",
    "threadpoolctl": "python3-threadpoolctl",
    "rosbags": "python3-rosbags-pip",
    "ai_edge_litert": "python3-ai-edge-litert-pip",
    "aiohttp": "python3-aiohttp",
    "distributed": "python3-distributed",
    "optuna": "python3-optuna",
}
OPTIONAL = {  # imported only where a feature needs it, with a message naming the pip package when absent
    "PIL", "pillow_heif",  # HEIC / HEIF phone photos (rps_perception.dataset)
    "mcap",  # reading a bag cut short record by record (rps_session.bag_reader)
}  # fmt: skip


def manifest(pkg: str) -> ET.Element:
    return ET.parse(SRC / pkg / "package.xml").getroot()


def declared(pkg: str) -> set[str]:
    root = manifest(pkg)
    return {e.text.strip() for tag in ("depend", "exec_depend") for e in root.iter(tag)}


def imported(pkg: str) -> set[str]:
    """The top-level modules the package's own code (not setup.py, not tests) imports."""
    top = {name.split(".")[0] for name in imported_modules(SRC / pkg / pkg)}
    return top - set(sys.stdlib_module_names) - {pkg}


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_xml_is_format_3_ament_python_and_named_after_its_folder(pkg):
    root = manifest(pkg)
    assert root.get("format") == "3" and root.findtext("name") == pkg
    assert root.find("export/build_type").text == "ament_python"


@pytest.mark.parametrize("pkg", PACKAGES)
def test_every_module_the_code_imports_is_a_declared_dependency(pkg):
    deps = declared(pkg)
    missing = sorted(
        f"{mod} ({ROSDEP_KEY.get(mod, mod)})"
        for mod in imported(pkg) - OPTIONAL
        if ROSDEP_KEY.get(mod, mod) not in deps
    )
    assert not missing, f"{pkg}/package.xml does not declare: {', '.join(missing)}"


def test_the_check_sees_imports_inside_functions_too():
    # rps_session's bag reader imports mcap only in its fallback; the walk must find it there
    assert "mcap" in imported("rps_session") and "rclpy" in imported("rps_common")
