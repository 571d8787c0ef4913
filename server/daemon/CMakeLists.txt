# daemon/: qcard. The handlers, worker and metrics are a library so that the
# routing fuzz target (tests/fuzz) links the same code as the daemon.
add_library(qcdaemon STATIC api.c worker.c metrics.c)
target_include_directories(qcdaemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qcdaemon PUBLIC qcdoc qcstore qchttp qcsys)
add_executable(qcard qcard_main.c)
target_link_libraries(qcard PRIVATE qcdaemon)
set_target_properties(qcard PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
