# qcard.cmake - the daemon and its store, included by the top-level
# CMakeLists.txt. qcstore (SQLite + the embedded migrations) is its own
# library so that tests/server/test_store.c can link it without the HTTP
# side; qcard links qcserver (jobspec, result, pool), qcstore,
# libmicrohttpd and SQLite.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd>=0.9.75)

file(GLOB QCARD_SQL CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/sql/*.sql)
set(QCARD_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_migrations.c)
add_custom_command(
  OUTPUT ${QCARD_MIGRATIONS_C}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${CMAKE_SOURCE_DIR}/schema/sql -DOUT=${QCARD_MIGRATIONS_C}
          -P ${CMAKE_SOURCE_DIR}/server/embed_sql.cmake
  DEPENDS ${QCARD_SQL} ${CMAKE_SOURCE_DIR}/server/embed_sql.cmake
  COMMENT "Embedding schema/sql migrations"
  VERBATIM)

add_library(qcstore STATIC ${CMAKE_SOURCE_DIR}/server/store.c ${CMAKE_SOURCE_DIR}/server/qcd_util.c
                           ${QCARD_MIGRATIONS_C})
target_include_directories(qcstore PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(qcstore PUBLIC PkgConfig::SQLITE3 Threads::Threads)

# The store test is globbed by the top-level file (tests/server/test_*.c)
# and links qcserver; it also needs the store. The test target is defined
# after this file is included, so attach the link once everything exists.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL qcard_link_store_test)
function(qcard_link_store_test)
  if(TARGET test_store)
    target_link_libraries(test_store PRIVATE qcstore)
  endif()
endfunction()

# qcard needs the whole pipeline; until every piece has landed in the tree
# the build skips it rather than breaking everyone's build.
set(QCARD_NEEDS core/pipeline.c server/jobspec.c server/result.c server/pool.c)
set(QCARD_MISSING "")
foreach(f ${QCARD_NEEDS})
  if(NOT EXISTS ${CMAKE_SOURCE_DIR}/${f})
    list(APPEND QCARD_MISSING ${f})
  endif()
endforeach()
if(QCARD_MISSING)
  message(STATUS "qcard: not built yet, missing ${QCARD_MISSING}")
else()
  add_executable(qcard
    ${CMAKE_SOURCE_DIR}/server/qcard_main.c
    ${CMAKE_SOURCE_DIR}/server/http.c
    ${CMAKE_SOURCE_DIR}/server/api.c
    ${CMAKE_SOURCE_DIR}/server/static.c
    ${CMAKE_SOURCE_DIR}/server/worker.c
    ${CMAKE_SOURCE_DIR}/server/metrics.c
    ${CMAKE_SOURCE_DIR}/server/log.c)
  target_link_libraries(qcard PRIVATE qcserver qcstore PkgConfig::MHD PkgConfig::SQLITE3)
  set_target_properties(qcard PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
