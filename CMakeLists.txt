cmake_minimum_required(VERSION 3.25)
project(workzone VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WORKZONE_WERROR "Treat warnings as errors" OFF)
option(WORKZONE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WORKZONE_BUILD_TESTS "Build the tests" ON)
option(WORKZONE_BUILD_BENCH "Build the benchmarks" ON)

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tl-expected REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of the fleet plan's videos
find_package(PkgConfig REQUIRED)
pkg_check_modules(TESSERACT IMPORTED_TARGET tesseract)

# ONNX Runtime comes from the npm package unpacked by scripts/setup.sh into .deps/onnxruntime.
set(WORKZONE_ORT_ROOT "${CMAKE_SOURCE_DIR}/.deps/onnxruntime" CACHE PATH "ONNX Runtime root (include/, lib/)")
find_library(ORT_LIBRARY onnxruntime PATHS "${WORKZONE_ORT_ROOT}/lib" NO_DEFAULT_PATH)
find_path(ORT_INCLUDE_DIR onnxruntime_cxx_api.h PATHS "${WORKZONE_ORT_ROOT}/include" NO_DEFAULT_PATH)
if(ORT_LIBRARY AND ORT_INCLUDE_DIR)
  set(WORKZONE_HAVE_ORT ON)
  add_library(onnxruntime::onnxruntime SHARED IMPORTED)
  set_target_properties(onnxruntime::onnxruntime PROPERTIES
    IMPORTED_LOCATION "${ORT_LIBRARY}" INTERFACE_INCLUDE_DIRECTORIES "${ORT_INCLUDE_DIR}")
  message(STATUS "workzone: ONNX Runtime found in ${WORKZONE_ORT_ROOT}")
else()
  set(WORKZONE_HAVE_ORT OFF)
  message(WARNING "workzone: ONNX Runtime not found (run scripts/setup.sh); ONNX stages report an error at run time")
endif()

add_library(workzone_warnings INTERFACE)
target_compile_options(workzone_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(WORKZONE_WERROR)
  target_compile_options(workzone_warnings INTERFACE -Werror)
endif()
if(WORKZONE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Each pipeline stage lives in its own folder under src/workzone; the library is all of them.
file(GLOB_RECURSE WORKZONE_SOURCES CONFIGURE_DEPENDS src/workzone/*.cpp)
if(NOT WORKZONE_HAVE_ORT)
  list(FILTER WORKZONE_SOURCES EXCLUDE REGEX ".*_ort\\.cpp$")
endif()
add_library(workzone_lib STATIC ${WORKZONE_SOURCES})
target_include_directories(workzone_lib PUBLIC src)
target_link_libraries(workzone_lib
  PUBLIC ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog tl::expected Threads::Threads
  PRIVATE workzone_warnings OpenSSL::Crypto)
if(WORKZONE_HAVE_ORT)
  target_link_libraries(workzone_lib PUBLIC onnxruntime::onnxruntime)
  target_compile_definitions(workzone_lib PUBLIC WORKZONE_HAVE_ORT=1)
endif()
if(TESSERACT_FOUND)
  target_link_libraries(workzone_lib PUBLIC PkgConfig::TESSERACT)
  target_compile_definitions(workzone_lib PUBLIC WORKZONE_HAVE_TESSERACT=1)
endif()
target_compile_definitions(workzone_lib PUBLIC
  WORKZONE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  WORKZONE_DEPS_DIR="${CMAKE_SOURCE_DIR}/.deps")

file(GLOB WORKZONE_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(workzone ${WORKZONE_CLI_SOURCES})
target_link_libraries(workzone PRIVATE workzone_lib CLI11::CLI11 workzone_warnings)
set_target_properties(workzone PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

# Small ONNX fixture models made by our own tool (Debian python3-onnx) for the model-backed stages' tests.
find_program(WORKZONE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(WORKZONE_FIXTURE_DIR "${CMAKE_BINARY_DIR}/fixtures")
file(GLOB WORKZONE_FIXTURE_TOOLS CONFIGURE_DEPENDS tools/fixtures/*.py)
add_custom_command(OUTPUT "${WORKZONE_FIXTURE_DIR}/stamp"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${WORKZONE_FIXTURE_DIR}"
  COMMAND ${WORKZONE_SYSTEM_PYTHON} "${CMAKE_SOURCE_DIR}/tools/make_fixture_models.py" "${WORKZONE_FIXTURE_DIR}"
  COMMAND ${CMAKE_COMMAND} -E touch "${WORKZONE_FIXTURE_DIR}/stamp"
  DEPENDS "${CMAKE_SOURCE_DIR}/tools/make_fixture_models.py" ${WORKZONE_FIXTURE_TOOLS}
  COMMENT "Generating ONNX fixture models")
add_custom_target(workzone_fixtures ALL DEPENDS "${WORKZONE_FIXTURE_DIR}/stamp")

if(WORKZONE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WORKZONE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
