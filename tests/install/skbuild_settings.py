"""What scikit-build-core would pass to CMake for this pyproject.toml, for wheel_test.cmake.

Debian 12 has no scikit-build-core and this machine no package index, so `pip install .` cannot
run here. This script reads pyproject.toml with tomllib and writes, for the interpreter that
runs it (the one a wheel is built for):

  TMP/build/CMakeInit.txt         the initial cache scikit-build-core writes and passes with -C
                                  (SKBUILD=2, SKBUILD_PROJECT_NAME/VERSION, SKBUILD_STATE=wheel,
                                  SKBUILD_{PLATLIB,DATA,HEADERS,SCRIPTS,NULL}_DIR, the Python
                                  hints for FindPython, SKBUILD_SOABI, CMAKE_PREFIX_PATH);
  OUT.cmake                       the rest of the run as CMake variables: build type, the -D of
                                  [tool.scikit-build.cmake.define] and cmake.args, build.targets,
                                  install.components, install.strip, the install prefix (the
                                  platlib directory + wheel.install-dir) and the Python packages
                                  scikit-build-core would copy into the wheel itself.

Following scikit-build-core's builder/builder.py, build/wheel.py and cmake.py (0.10/0.11). A
[tool.scikit-build] key this emulation does not know is an error, so that the test cannot pass
on a pyproject.toml it does not understand.

Usage: python3 skbuild_settings.py SOURCE_DIR TMP OUT.cmake   (TMP/build, TMP/wheel/{platlib,...})
"""
import os
import pathlib
import sys
import sysconfig
import tomllib

# The settings whose effect on the CMake run is emulated below (dotted, as in the docs).
KNOWN = {
    "cmake.version", "cmake.minimum-version", "cmake.build-type", "cmake.define", "cmake.args",
    "cmake.source-dir", "cmake.verbose", "build.targets", "build.verbose", "install.components",
    "install.strip", "wheel.packages", "wheel.install-dir", "wheel.license-files",
    "minimum-version", "build-dir", "logging.level", "sdist.include", "sdist.exclude",
}


def flatten(table, prefix=""):
    for key, value in table.items():
        name = prefix + key
        if isinstance(value, dict) and name != "cmake.define":
            yield from flatten(value, name + ".")
        else:
            yield name, value


def define_value(value):
    # scikit-build-core's CMakeSettingsDefine: booleans as TRUE/FALSE, lists joined with ';'.
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, list):
        return ";".join(define_value(v) for v in value)
    return str(value)


def cmake_str(value):
    return "[===[" + str(value) + "]===]"


def main():
    source, tmp, out = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
    wheel, build = tmp / "wheel", tmp / "build"  # as build/wheel.py lays out its temporary dir
    with open(source / "pyproject.toml", "rb") as f:
        pyproject = tomllib.load(f)
    project = pyproject["project"]
    settings = pyproject.get("tool", {}).get("scikit-build", {})
    flat = dict(flatten(settings))
    unknown = sorted(k for k in flat if k not in KNOWN)
    if unknown:
        sys.exit("wheel_test: pyproject.toml sets " + ", ".join(unknown) +
                 " which tests/install/skbuild_settings.py does not emulate")
    backend = pyproject.get("build-system", {}).get("build-backend")
    if backend != "scikit_build_core.build":
        sys.exit(f"wheel_test: build-backend is {backend!r}, not scikit_build_core.build")

    name = project["name"]
    version = project["version"]  # static: scikit-build-core requires it (or a plugin)
    release = ".".join(p for p in version.split("+")[0].split(".") if p.isdigit())
    canonical = name.replace("-", "_").replace(".", "_")
    # install.strip defaults to true (scikit-build-core >= 0.5); wheel.install-dir to "".
    strip = flat.get("install.strip", True)
    install_dir = flat.get("wheel.install-dir", "")
    if ".." in install_dir or install_dir.startswith("/"):
        sys.exit("wheel_test: wheel.install-dir must be relative and without '..'")

    wheel_dirs = {k: wheel / k for k in ("platlib", "data", "headers", "scripts", "null")}
    for d in [*wheel_dirs.values(), build]:
        d.mkdir(parents=True, exist_ok=True)

    # The initial cache (CMaker.init_cache): strings as STRING, paths as PATH, all FORCE.
    include = pathlib.Path(sysconfig.get_path("include"))
    cache = {"SKBUILD": "2", "SKBUILD_CORE_VERSION": "0.0+featurelines-wheel-test",
             "SKBUILD_PROJECT_NAME": canonical, "SKBUILD_PROJECT_VERSION": release,
             "SKBUILD_PROJECT_VERSION_FULL": version}
    for k, v in wheel_dirs.items():
        cache[f"SKBUILD_{k.upper()}_DIR"] = v
    cache["SKBUILD_STATE"] = "wheel"
    cache["PYTHON_EXECUTABLE"] = pathlib.Path(sys.executable)
    cache["PYTHON_INCLUDE_DIR"] = include
    for p in ("Python", "Python3"):
        cache[f"{p}_EXECUTABLE"] = pathlib.Path(sys.executable)
        cache[f"{p}_ROOT_DIR"] = pathlib.Path(sys.base_exec_prefix)
        cache[f"{p}_INCLUDE_DIR"] = include
        cache[f"{p}_FIND_REGISTRY"] = "NEVER"
        try:
            import numpy
            cache[f"{p}_NumPy_INCLUDE_DIR"] = pathlib.Path(numpy.get_include())
        except ImportError:
            pass
    # Not the limited API (wheel.py-api unset): the interpreter's own SOABI.
    cache["SKBUILD_SOABI"] = sysconfig.get_config_var("SOABI") or ""
    cache["SKBUILD_SABI_COMPONENT"] = ""
    cache["SKBUILD_SABI_VERSION"] = ""
    with open(build / "CMakeInit.txt", "w", encoding="utf-8") as f:
        for k, v in cache.items():
            kind = "PATH" if isinstance(v, pathlib.Path) else "STRING"
            f.write(f'set({k} {cmake_str(v)} CACHE {kind} "" FORCE)\n')
        # search.site-packages (default true): the build environment's site-packages.
        f.write(f'set(CMAKE_PREFIX_PATH {cmake_str(sysconfig.get_path("purelib"))} CACHE PATH "" FORCE)\n')
        f.write('set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE "BOTH" CACHE PATH "")\n')

    # The Python packages scikit-build-core copies into the wheel besides what CMake installs:
    # wheel.packages, or when unset the first of src/NAME, python/NAME, NAME with an __init__.
    packages = flat.get("wheel.packages")
    if packages is None:
        packages = []
        for base in ("src", "python", "."):
            p = source / base / canonical
            if (p / "__init__.py").is_file() or (p / "__init__.pyi").is_file():
                packages = [str(p.relative_to(source))]
                break

    defines = [f"-D{k}={define_value(v)}" for k, v in flat.get("cmake.define", {}).items()]
    args = list(flat.get("cmake.args", []))
    # CMAKE_ARGS from the environment, minus the two scikit-build-core refuses.
    args += [a for a in os.environ.get("CMAKE_ARGS", "").split()
             if not a.startswith(("-DCMAKE_BUILD_TYPE", "-DCMAKE_INSTALL_PREFIX"))]
    targets = flat.get("build.targets", [])
    components = flat.get("install.components", [])

    def lst(values):
        return " ".join(cmake_str(v) for v in values)

    with open(out, "w", encoding="utf-8") as f:
        f.write(f"set(SK_SOURCE_DIR {cmake_str(source / flat.get('cmake.source-dir', '.'))})\n")
        f.write(f"set(SK_BUILD_DIR {cmake_str(build)})\n")
        f.write(f"set(SK_BUILD_TYPE {cmake_str(flat.get('cmake.build-type', 'Release'))})\n")
        f.write(f"set(SK_CMAKE_ARGS {lst(defines + args)})\n")
        f.write(f"set(SK_TARGETS {lst(targets)})\n")
        f.write(f"set(SK_COMPONENTS {lst(components)})\n")
        f.write(f"set(SK_STRIP {'ON' if strip else 'OFF'})\n")
        f.write(f"set(SK_PLATLIB_DIR {cmake_str(wheel_dirs['platlib'])})\n")
        f.write(f"set(SK_INSTALL_PREFIX {cmake_str(wheel_dirs['platlib'] / install_dir)})\n")
        f.write(f"set(SK_PACKAGES {lst(packages)})\n")
        f.write(f"set(SK_VERSION {cmake_str(version)})\n")
        f.write(f"set(SK_EXT_SUFFIX {cmake_str(sysconfig.get_config_var('EXT_SUFFIX'))})\n")


if __name__ == "__main__":
    main()
