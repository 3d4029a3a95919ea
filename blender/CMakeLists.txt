# The Blender add-on (blender/quadcage_blender, docs/blender.md) zipped as
# ${CMAKE_BINARY_DIR}/quadcage_blender.zip, with the compiled Python module and its stub inside the
# add-on folder when the module is built (the add-on looks for it next to itself), and its test
# (tests/blender/test_addon.py in `blender -b`, label blender; skipped when blender is absent).
file(GLOB QC_BLENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/quadcage_blender/*.py)
set(QC_BLENDER_STAGE ${CMAKE_BINARY_DIR}/blender_addon)
set(QC_BLENDER_ZIP ${CMAKE_BINARY_DIR}/quadcage_blender.zip)
set(QC_BLENDER_MODULE_FILES "")
set(QC_BLENDER_DEPENDS ${QC_BLENDER_SOURCES})
if(TARGET quadcage_python)
  set(QC_BLENDER_MODULE_FILES $<TARGET_FILE:quadcage_python> ${PROJECT_SOURCE_DIR}/python/quadcage.pyi)
  list(APPEND QC_BLENDER_DEPENDS quadcage_python ${PROJECT_SOURCE_DIR}/python/quadcage.pyi)
endif()
add_custom_command(
  OUTPUT ${QC_BLENDER_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${QC_BLENDER_STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${QC_BLENDER_STAGE}/quadcage_blender
  COMMAND ${CMAKE_COMMAND} -E copy ${QC_BLENDER_SOURCES} ${QC_BLENDER_MODULE_FILES} ${QC_BLENDER_STAGE}/quadcage_blender/
  COMMAND ${CMAKE_COMMAND} -E rm -f ${QC_BLENDER_ZIP}
  COMMAND ${CMAKE_COMMAND} -E chdir ${QC_BLENDER_STAGE} ${CMAKE_COMMAND} -E tar cf ${QC_BLENDER_ZIP} --format=zip quadcage_blender
  DEPENDS ${QC_BLENDER_DEPENDS}
  COMMENT "Zipping the Blender add-on into quadcage_blender.zip"
  VERBATIM)
add_custom_target(quadcage_blender_zip ALL DEPENDS ${QC_BLENDER_ZIP})

if(QC_BUILD_TESTS AND TARGET quadcage_python)
  enable_testing()
  add_test(NAME blender_addon
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/blender/run_blender.py
                   ${PROJECT_SOURCE_DIR}/tests/blender/test_addon.py -- --zip ${QC_BLENDER_ZIP})
  set_tests_properties(blender_addon PROPERTIES
                       ENVIRONMENT "QC_TEST_DATA_DEFAULT=${QC_TEST_DATA}"
                       LABELS blender SKIP_RETURN_CODE 77 TIMEOUT 600)
  # The interactive path (modal operator, worker thread, status bar, Esc, undo) in a windowed
  # Blender on a virtual X server; skipped without blender or xvfb-run.
  add_test(NAME blender_addon_modal
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/blender/run_blender.py --gui
                   ${PROJECT_SOURCE_DIR}/tests/blender/test_modal.py -- --zip ${QC_BLENDER_ZIP})
  set_tests_properties(blender_addon_modal PROPERTIES LABELS blender SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
