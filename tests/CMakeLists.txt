find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per stage folder (tests/<stage>/*.cpp), so a stage's tests build and run on their own.
file(GLOB WORKZONE_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${WORKZONE_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND NOT dir MATCHES "/data$")
    get_filename_component(stage ${dir} NAME)
    file(GLOB stage_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(stage_sources)
      add_executable(test_${stage} ${stage_sources})
      target_link_libraries(test_${stage} PRIVATE workzone_lib GTest::gtest GTest::gtest_main GTest::gmock workzone_warnings)
      target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${stage} PRIVATE
        WORKZONE_FIXTURE_DIR="${WORKZONE_FIXTURE_DIR}"
        WORKZONE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        WORKZONE_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
        WORKZONE_CLI_PATH="$<TARGET_FILE:workzone>")
      add_dependencies(test_${stage} workzone workzone_fixtures)
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()

# Leave-one-clip-out cross-validation of the crop verifier and the cue preset on the labelled shared clips
# (tools/crop_verifier/cv.py with the shipped fold models): fails when the held-out mean frame accuracy drops
# below the figure the README states. Not under the sanitizers (it runs ~30 plain runs of workzone).
if(NOT WORKZONE_SANITIZE)
  add_test(NAME CropVerifier.CrossValidatedFrameAccuracy
    COMMAND ${WORKZONE_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tools/crop_verifier/cv.py
      --workzone $<TARGET_FILE:workzone> --out ${CMAKE_BINARY_DIR}/cv --rerun --check-min 0.67)
  set_tests_properties(CropVerifier.CrossValidatedFrameAccuracy PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 1200 ENVIRONMENT "WORKZONE_SHARED_DIR=${CMAKE_SOURCE_DIR}/../shared")
endif()

# `workzone fleet` on a real single-node Slurm that the script starts and stops (skipped, saying why, when
# it cannot: not root, slurm-wlm or munge absent). Not under the sanitizers: test_fleet runs the same code
# in-process there, and the scheduler round trips would only add CI time.
if(NOT WORKZONE_SANITIZE)
  add_test(NAME fleet.SlurmEndToEnd
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fleet/slurm_end_to_end.sh $<TARGET_FILE:workzone>
                   ${CMAKE_SOURCE_DIR}/scripts/slurm_local.sh)
  set_tests_properties(fleet.SlurmEndToEnd PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
