cmake_minimum_required(VERSION 3.18)
project(qcar VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

option(QCAR_WERROR "Treat warnings as errors" ON)
set(QCAR_SANITIZER "" CACHE STRING "Sanitizers: '', 'address' (ASan+UBSan+LSan), 'thread', 'fuzzer'")

set(QCAR_WARNINGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wformat=2)
if(QCAR_WERROR)
  list(APPEND QCAR_WARNINGS -Werror)
endif()
add_compile_options(${QCAR_WARNINGS})
add_compile_definitions(_POSIX_C_SOURCE=200809L)

if(QCAR_SANITIZER STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(QCAR_SANITIZER STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(QCAR_SANITIZER STREQUAL "fuzzer")
  # libFuzzer targets (tests/fuzz) with ASan+UBSan; clang only (CC=clang).
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "QCAR_SANITIZER=fuzzer needs clang (CC=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(NOT QCAR_SANITIZER STREQUAL "")
  message(FATAL_ERROR "QCAR_SANITIZER=${QCAR_SANITIZER}: use '', address, thread or fuzzer")
endif()

# core/: the numerics. Links libm only; the compiler enforces the boundary.
file(GLOB QCAR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/*.c)
add_library(qccore STATIC ${QCAR_CORE_SOURCES})
target_include_directories(qccore PUBLIC ${CMAKE_SOURCE_DIR}/core)
target_link_libraries(qccore PUBLIC m)
# The simulation kernel: full optimisation and FMA contraction (the kernel's
# x86-64-v3/v4 clones use FMA; see core/model.c).
set_source_files_properties(${CMAKE_SOURCE_DIR}/core/model.c PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=fast")

find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
find_package(Threads REQUIRED)

# server/: the translation layer shared by qcar and qcard.
set(QCAR_SERVER_LIB_SOURCES)
foreach(f jobspec.c result.c pool.c utf8.c)
  if(EXISTS ${CMAKE_SOURCE_DIR}/server/${f})
    list(APPEND QCAR_SERVER_LIB_SOURCES ${CMAKE_SOURCE_DIR}/server/${f})
  endif()
endforeach()
add_library(qcserver STATIC ${QCAR_SERVER_LIB_SOURCES})
target_include_directories(qcserver PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(qcserver PUBLIC qccore PkgConfig::JANSSON Threads::Threads)
target_compile_definitions(qcserver PUBLIC QCAR_VERSION="${PROJECT_VERSION}")

if(EXISTS ${CMAKE_SOURCE_DIR}/server/qcar_main.c)
  add_executable(qcar ${CMAKE_SOURCE_DIR}/server/qcar_main.c ${CMAKE_SOURCE_DIR}/server/bench.c)
  target_link_libraries(qcar PRIVATE qcserver)
  set_target_properties(qcar PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

option(QCAR_WITH_DAEMON "Build the qcard daemon" ON)
if(QCAR_WITH_DAEMON AND EXISTS ${CMAKE_SOURCE_DIR}/server/qcard.cmake)
  include(${CMAKE_SOURCE_DIR}/server/qcard.cmake)
endif()

enable_testing()
file(GLOB QCAR_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/core/test_*.c)
foreach(t ${QCAR_CORE_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_executable(${name} ${t})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE qccore)
  target_compile_definitions(${name} PRIVATE QCAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME core.${name} COMMAND ${name})
endforeach()
file(GLOB QCAR_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/server/test_*.c)
foreach(t ${QCAR_SERVER_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_executable(${name} ${t})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE qcserver)
  target_compile_definitions(${name} PRIVATE QCAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME server.${name} COMMAND ${name})
endforeach()
if(EXISTS ${CMAKE_SOURCE_DIR}/tests/cli.cmake)
  include(${CMAKE_SOURCE_DIR}/tests/cli.cmake)
endif()

# Fuzz targets (tests/fuzz): libFuzzer binaries in a QCAR_SANITIZER=fuzzer
# build; in every other build the same targets link a small driver that
# replays the regression inputs (tests/fuzz/regress/<target>) under ctest.
if(TARGET qcard)
  set(QCAR_FUZZ_DAEMON_SOURCES
    ${CMAKE_SOURCE_DIR}/server/http.c ${CMAKE_SOURCE_DIR}/server/api.c
    ${CMAKE_SOURCE_DIR}/server/static.c ${CMAKE_SOURCE_DIR}/server/worker.c
    ${CMAKE_SOURCE_DIR}/server/metrics.c ${CMAKE_SOURCE_DIR}/server/log.c)
  foreach(t jobspec route)
    set(src ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_${t}.c)
    if(QCAR_SANITIZER STREQUAL "fuzzer")
      add_executable(fuzz_${t} ${src})
      target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    else()
      add_executable(fuzz_${t} ${src} ${CMAKE_SOURCE_DIR}/tests/fuzz/driver.c)
    endif()
    target_link_libraries(fuzz_${t} PRIVATE qcserver)
    if(t STREQUAL "route")
      target_sources(fuzz_${t} PRIVATE ${QCAR_FUZZ_DAEMON_SOURCES})
      target_link_libraries(fuzz_${t} PRIVATE qcstore PkgConfig::MHD PkgConfig::SQLITE3)
    endif()
    set(replay "")
    if(QCAR_SANITIZER STREQUAL "fuzzer")
      set(replay -runs=0) # run each input once, do not fuzz
    endif()
    add_test(NAME fuzz.regress_${t}
             COMMAND fuzz_${t} ${replay} ${CMAKE_SOURCE_DIR}/tests/fuzz/regress/${t})
  endforeach()
endif()
