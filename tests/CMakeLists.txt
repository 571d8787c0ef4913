# tests/: laid out like the code. C tests are ctest programs named
# <folder>.<test>; the node suites (api, hostile, crash, load, tsan, pg, web)
# run against the real daemon from scripts/test.sh.

# qc_add_tests(FOLDER LIBS...): one test program per FOLDER/test_*.c.
function(qc_add_tests folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.c)
  foreach(t ${srcs})
    get_filename_component(name ${t} NAME_WE)
    add_executable(${name} ${t})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_compile_definitions(${name} PRIVATE QCAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_test(NAME ${folder}.${name} COMMAND ${name})
  endforeach()
endfunction()

qc_add_tests(core qccore)
qc_add_tests(doc qcdoc)
qc_add_tests(store qcstore)
# Slow tests (over ~5 s; scripts/test.sh runs them apart with ctest -L slow):
# the spectral evaluation against 2 x 16 time-domain roads of 100 s.
set_tests_properties(core.test_fidelity PROPERTIES LABELS slow)
# The optimizers against external reference hypervolumes (ZDT, 5 seeds each).
set_tests_properties(core.test_mo_targets PROPERTIES LABELS slow)

# The pipeline end to end reads its jobs and compares result bytes through the
# document layer, and runs on the thread pool.
target_link_libraries(test_pipeline PRIVATE qcdoc qcsys)
# The road pool is built and simulated on the thread pool too.
target_link_libraries(test_roadpool PRIVATE qcsys)
# NSGA-II and the optimizer interface run pipelines on the thread pool.
target_link_libraries(test_nsga2 PRIVATE qcsys)

# Slow tests (paper-sized runs, several seconds each): label "slow", run by
# scripts/test.sh as `ctest -L slow` on the plain build only.
qc_add_tests(slow qcdoc qcsys)
set_tests_properties(slow.test_verdict PROPERTIES LABELS slow)

# CLI: the real qcar binary driven by a shell script.
add_test(NAME cli.qcar COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:qcar>)
# robust.objectives: fronts of one's choice against qcar eval of their designs.
add_test(NAME cli.objectives COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_objectives.sh $<TARGET_FILE:qcar>)
# qcar eval --points: 2000 rows against 2000 single evals, bit for bit (~20 s;
# 100 under the sanitizers, which the batch's parsing and kernel see all the same).
# "preset": its expansion, and the recommended setup on road seeds 1..4 (2
# under the sanitizers).
if(QCAR_SANITIZER STREQUAL "")
  add_test(NAME cli.preset COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_preset.sh $<TARGET_FILE:qcar> 4)
else()
  add_test(NAME cli.preset COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_preset.sh $<TARGET_FILE:qcar> 2)
endif()
if(QCAR_SANITIZER STREQUAL "")
  add_test(NAME cli.points COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_points.sh $<TARGET_FILE:qcar> 2000)
  # The OpenTURNS bridge (clients/python, examples/openturns_form.py): python3-openturns.
  add_test(NAME python.openturns COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/run.sh $<TARGET_FILE:qcar>
                                         $<TARGET_FILE:qcard>)
else()
  add_test(NAME cli.points COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_points.sh $<TARGET_FILE:qcar> 100)
endif()

# Fuzz targets (tests/fuzz): libFuzzer binaries in a QCAR_SANITIZER=fuzzer
# build; in every other build the same targets link a small driver that
# replays the regression inputs (tests/fuzz/regress/<target>) under ctest.
foreach(t jobspec route points)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${t}.c)
  if(QCAR_SANITIZER STREQUAL "fuzzer")
    add_executable(fuzz_${t} ${src})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/driver.c)
  endif()
  # Beside qcard, where tests/fuzz/run.sh looks for them.
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  if(t STREQUAL "route")
    target_link_libraries(fuzz_${t} PRIVATE qcdaemon)
  else()
    target_link_libraries(fuzz_${t} PRIVATE qcdoc)
  endif()
  set(replay "")
  if(QCAR_SANITIZER STREQUAL "fuzzer")
    set(replay -runs=0) # run each input once, do not fuzz
  endif()
  add_test(NAME fuzz.regress_${t} COMMAND fuzz_${t} ${replay}
                                          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regress/${t})
endforeach()

# Benchmark programs (bench/, not tests): MOQPSO on the ZDT problems, with its
# own copy of core/moqpso.c built with the ablation switches
# (build/tests/moqpso_zdt, see bench/moqpso_zdt.c).
add_executable(moqpso_zdt ${PROJECT_SOURCE_DIR}/bench/moqpso_zdt.c ${PROJECT_SOURCE_DIR}/core/moqpso.c)
target_compile_definitions(moqpso_zdt PRIVATE QC_MOQPSO_ABLATION)
target_link_libraries(moqpso_zdt PRIVATE qccore)
