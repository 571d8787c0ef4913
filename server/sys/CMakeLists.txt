# sys/: small system helpers with no knowledge of jobs, HTTP or storage, and
# the one JSON writer.
add_library(qcsys STATIC jsonw.c log.c pool.c qcd_util.c sbuf.c utf8.c)
target_include_directories(qcsys PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qcsys PUBLIC qccore PkgConfig::JANSSON Threads::Threads)
