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

# PostgreSQL backend (server/store_pg.c, migrations schema/sql/pg): on by
# default and then libpq (Debian: libpq-dev) is required; -DQCAR_POSTGRES=OFF
# builds without it (qcard then refuses postgresql:// URIs with a message).
option(QCAR_POSTGRES "PostgreSQL backend for qcard (needs libpq)" ON)
if(QCAR_POSTGRES)
  pkg_check_modules(LIBPQ IMPORTED_TARGET libpq)
  if(NOT LIBPQ_FOUND)
    message(FATAL_ERROR "qcard: libpq not found. Install it (Debian: apt-get install libpq-dev, "
                        "or scripts/deps.sh) or configure with -DQCAR_POSTGRES=OFF to build "
                        "without the PostgreSQL backend.")
  endif()
endif()
file(GLOB QCARD_PG_SQL CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/sql/pg/*.sql)
set(QCARD_PG_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_pg_migrations.c)
add_custom_command(
  OUTPUT ${QCARD_PG_MIGRATIONS_C}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${CMAKE_SOURCE_DIR}/schema/sql/pg -DOUT=${QCARD_PG_MIGRATIONS_C}
          -DVAR=qcd_pg_migrations -DCOUNT=qcd_pg_nmigrations
          -P ${CMAKE_SOURCE_DIR}/server/embed_sql.cmake
  DEPENDS ${QCARD_PG_SQL} ${CMAKE_SOURCE_DIR}/server/embed_sql.cmake
  COMMENT "Embedding schema/sql/pg migrations"
  VERBATIM)

add_library(qcstore STATIC ${CMAKE_SOURCE_DIR}/server/store.c ${CMAKE_SOURCE_DIR}/server/qcd_util.c
                           ${CMAKE_SOURCE_DIR}/server/store_pg.c
                           ${QCARD_MIGRATIONS_C} ${QCARD_PG_MIGRATIONS_C})
target_include_directories(qcstore PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(qcstore PUBLIC qcserver PkgConfig::SQLITE3 Threads::Threads)
if(QCAR_POSTGRES)
  target_link_libraries(qcstore PUBLIC PkgConfig::LIBPQ)
else()
  target_compile_definitions(qcstore PRIVATE QCAR_NO_POSTGRES)
endif()

# The PostgreSQL store test (tests/pg/test_store_pg.c) needs a server:
# tests/pg/run.sh runs it on its throwaway cluster (QCAR_TEST_PG_URL), so it
# is built here but not registered with ctest (where it could only skip).
if(QCAR_POSTGRES)
  add_executable(test_store_pg ${CMAKE_SOURCE_DIR}/tests/pg/test_store_pg.c)
  target_include_directories(test_store_pg PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(test_store_pg PRIVATE qcstore PkgConfig::LIBPQ)
endif()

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
