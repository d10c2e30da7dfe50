# tests/install/: `cmake --install` into a temporary prefix, the installed nsr and Python
# package run from elsewhere, and an external CMake project on find_package(nsr_bullet)
# (install_test.sh says what it checks). It installs this build tree, so it needs every
# installed target built (a whole `cmake --build`, as the README's commands do).
set(NSR_INSTALL_TEST_PYTHON "")
if(TARGET nsr_python_core)
  set(NSR_INSTALL_TEST_PYTHON "${Python3_EXECUTABLE}")
endif()
add_test(NAME install_test
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${PROJECT_BINARY_DIR}"
                 "${PROJECT_SOURCE_DIR}" ${NSR_INSTALL_TEST_PYTHON})
# NSR_WITH_RENDER (ON or OFF): whether the installed nsr makes a snapshot or refuses it.
nsr_label_test(install_test slow)
set_tests_properties(install_test PROPERTIES
  ENVIRONMENT "NSR_WITH_RENDER=$<IF:$<BOOL:${NSR_WITH_RENDER}>,ON,OFF>")
