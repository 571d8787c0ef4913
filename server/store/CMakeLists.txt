# store/: the job store behind one interface (store.h), with the SQLite and
# PostgreSQL backends and their migrations (schema/sql, embedded at build
# time). The only folder that includes sqlite3.h or libpq-fe.h.
file(GLOB QCARD_SQL CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/sql/*.sql)
set(QCARD_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_migrations.c)
add_custom_command(
  OUTPUT ${QCARD_MIGRATIONS_C}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${PROJECT_SOURCE_DIR}/schema/sql -DOUT=${QCARD_MIGRATIONS_C}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  DEPENDS ${QCARD_SQL} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  COMMENT "Embedding schema/sql migrations"
  VERBATIM)

# PostgreSQL backend (store_pg.c, migrations schema/sql/pg): on by default and
# then libpq (Debian: libpq-dev) is required; -DQCAR_POSTGRES=OFF builds
# without it (qcard then refuses postgresql:// URIs with a message).
option(QCAR_POSTGRES "PostgreSQL backend for qcard (needs libpq)" ON)
if(QCAR_POSTGRES)
  pkg_check_modules(LIBPQ IMPORTED_TARGET GLOBAL libpq)
  if(NOT LIBPQ_FOUND)
    message(FATAL_ERROR "qcard: libpq not found. Install it (Debian: apt-get install libpq-dev, "
                        "or scripts/deps.sh) or configure with -DQCAR_POSTGRES=OFF to build "
                        "without the PostgreSQL backend.")
  endif()
endif()
file(GLOB QCARD_PG_SQL CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/sql/pg/*.sql)
set(QCARD_PG_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_pg_migrations.c)
add_custom_command(
  OUTPUT ${QCARD_PG_MIGRATIONS_C}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${PROJECT_SOURCE_DIR}/schema/sql/pg -DOUT=${QCARD_PG_MIGRATIONS_C}
          -DVAR=qcd_pg_migrations -DCOUNT=qcd_pg_nmigrations
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  DEPENDS ${QCARD_PG_SQL} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  COMMENT "Embedding schema/sql/pg migrations"
  VERBATIM)

add_library(qcstore STATIC store.c store_pg.c ${QCARD_MIGRATIONS_C} ${QCARD_PG_MIGRATIONS_C})
target_include_directories(qcstore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qcstore PUBLIC qcsys PRIVATE PkgConfig::SQLITE3)
if(QCAR_POSTGRES)
  target_link_libraries(qcstore PRIVATE PkgConfig::LIBPQ)
else()
  target_compile_definitions(qcstore PRIVATE QCAR_NO_POSTGRES)
endif()
