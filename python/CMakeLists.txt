# python/: the nsr_bullet Python package. The C++ extension nsr_bullet._core (bindings/*.cpp,
# pybind11 from Debian's python3-pybind11) and the pure-Python layer (nsr_bullet/*.py) are
# assembled in build/python/nsr_bullet, importable with PYTHONPATH=build/python.

# Debian's interpreter: its numpy and pybind11 are the Debian packages (another python3 earlier
# in PATH, e.g. pyenv's, would lack them). -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the nsr_bullet package")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "python/: pybind11 not found: install python3-pybind11 "
                      "(scripts/install_dependencies.sh) or configure with -DNSR_BUILD_PYTHON=OFF")
endif()

set(NSR_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/nsr_bullet")
pybind11_add_module(nsr_python_core MODULE NO_EXTRAS
  bindings/array_checks.cpp
  bindings/fetch_env_binding.cpp
  bindings/module.cpp
  bindings/policy_binding.cpp
  bindings/vector_env_binding.cpp
)
set_target_properties(nsr_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${NSR_PYTHON_PACKAGE_DIR}"
)
target_include_directories(nsr_python_core PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(nsr_python_core PRIVATE nsr_cpu_check nsr_experiments nsr_sim nsr_rl ${NSR_RENDER_LIBRARY})

# The pure-Python files, copied beside the extension (again whenever one changes).
file(GLOB NSR_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/nsr_bullet/*.py")
foreach(source ${NSR_PYTHON_SOURCES})
  get_filename_component(name "${source}" NAME)
  configure_file("${source}" "${NSR_PYTHON_PACKAGE_DIR}/${name}" COPYONLY)
endforeach()

# Where the tests and benchmarks find the package.
set(NSR_PYTHON_PATH "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
