# quadcage Python module: `import quadcage` via pybind11. Added by the top-level
# CMakeLists.txt when pybind11 is found (option QC_PYTHON). The module lands in
# ${CMAKE_BINARY_DIR}/python so `PYTHONPATH=build/python python3 -c "import quadcage"` works.

# The libraries are static; a Python extension is a shared object, so they need -fPIC
# (targets are global, so this works from here; quadcage_fit when the tree has fit/).
foreach(lib quadcage_core quadcage_remesh quadcage_subdiv quadcage_export quadcage_fit)
  if(TARGET ${lib})
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()

file(GLOB QC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The CLI executable is already the target `quadcage`: the module's target is quadcage_python,
# its file name quadcage.<abi>.so.
pybind11_add_module(quadcage_python ${QC_PYTHON_SOURCES})
target_link_libraries(quadcage_python PRIVATE quadcage_export quadcage_subdiv quadcage_remesh)
target_include_directories(quadcage_python PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(quadcage_python PRIVATE ${QC_WARNINGS})
set_target_properties(quadcage_python PROPERTIES OUTPUT_NAME quadcage LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# The type stub goes next to the module (IDEs and type checkers read it from the same folder).
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/quadcage.pyi
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/quadcage.pyi
                           ${CMAKE_BINARY_DIR}/python/quadcage.pyi
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/quadcage.pyi)
add_custom_target(quadcage_python_stub DEPENDS ${CMAKE_BINARY_DIR}/python/quadcage.pyi)
add_dependencies(quadcage_python quadcage_python_stub)

# Shared meshes: $QC_TEST_DATA when set, else the configured QC_TEST_DATA (as the C++ tests).
if(QC_BUILD_TESTS)
  enable_testing()
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/python -v)
  set_tests_properties(python_module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;QC_TEST_DATA_DEFAULT=${QC_TEST_DATA}"
                       LABELS python TIMEOUT 300)
  # pip install --no-build-isolation --prefix TMP . (setup.py), built in this tree (only the module
  # target, already up to date after the build), then imported from TMP by a fresh interpreter.
  add_test(NAME python_pip_install
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/pip_install.py ${PROJECT_SOURCE_DIR}
                   --build-dir ${CMAKE_BINARY_DIR})
  set_tests_properties(python_pip_install PROPERTIES LABELS python TIMEOUT 600)
endif()
