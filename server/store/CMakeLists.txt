# store/: the job store behind one interface (store.h): the backend-neutral
# front (store.c), the SQLite backend (store_sqlite.c) and the PostgreSQL
# backend (store_pg.c), each a table of methods (store_impl.h), with their
# migrations (schema/sql, schema/sql/pg, embedded at build time). The only
# folder that includes sqlite3.h or libpq-fe.h.
file(GLOB QCARD_SQL CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/sql/*.sql)
set(QCARD_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_sqlite_migrations.c)
add_custom_command(
  OUTPUT ${QCARD_MIGRATIONS_C}
  COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${PROJECT_SOURCE_DIR}/schema/sql -DOUT=${QCARD_MIGRATIONS_C}
          -DVAR=qcd_sqlite_migrations -DCOUNT=qcd_sqlite_nmigrations
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  DEPENDS ${QCARD_SQL} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
  COMMENT "Embedding schema/sql migrations"
  VERBATIM)

add_library(qcstore STATIC store.c store_sqlite.c ${QCARD_MIGRATIONS_C})
target_include_directories(qcstore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qcstore PUBLIC qcsys PRIVATE PkgConfig::SQLITE3)

# PostgreSQL backend (store_pg.c, migrations schema/sql/pg): on by default and
# then libpq (Debian: libpq-dev) is required; -DQCAR_POSTGRES=OFF builds
# without it: store_pg.c is not compiled, and qcd_store_open refuses
# postgresql:// URIs with a message.
option(QCAR_POSTGRES "PostgreSQL backend for qcard (needs libpq)" ON)
if(QCAR_POSTGRES)
  pkg_check_modules(LIBPQ IMPORTED_TARGET GLOBAL libpq)
  if(NOT LIBPQ_FOUND)
    message(FATAL_ERROR "qcard: libpq not found. Install it (Debian: apt-get install libpq-dev, "
                        "or scripts/deps.sh) or configure with -DQCAR_POSTGRES=OFF to build "
                        "without the PostgreSQL backend.")
  endif()
  file(GLOB QCARD_PG_SQL CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/sql/pg/*.sql)
  set(QCARD_PG_MIGRATIONS_C ${CMAKE_BINARY_DIR}/generated/qcd_pg_migrations.c)
  add_custom_command(
    OUTPUT ${QCARD_PG_MIGRATIONS_C}
    COMMAND ${CMAKE_COMMAND} -DSQL_DIR=${PROJECT_SOURCE_DIR}/schema/sql/pg
            -DOUT=${QCARD_PG_MIGRATIONS_C} -DVAR=qcd_pg_migrations -DCOUNT=qcd_pg_nmigrations
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
    DEPENDS ${QCARD_PG_SQL} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
    COMMENT "Embedding schema/sql/pg migrations"
    VERBATIM)
  target_sources(qcstore PRIVATE store_pg.c ${QCARD_PG_MIGRATIONS_C})
  target_compile_definitions(qcstore PRIVATE QCAR_WITH_POSTGRES)
  target_link_libraries(qcstore PRIVATE PkgConfig::LIBPQ)
endif()
