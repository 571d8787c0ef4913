# server/: everything around the numerics, one folder (and one library) per
# responsibility. A wing links only what it needs, so the compiler keeps the
# layering:
#   sys/    qcsys    pool, clocks, ids and tokens, log, UTF-8,
#                    the one JSON writer                       (pthreads, jansson)
#   doc/    qcdoc    job spec, evaluate request, result and eval
#                    documents                                 (core, jansson)
#   store/  qcstore  the store interface, SQLite and PostgreSQL backends,
#                    migrations, crash points                  (sqlite3, libpq)
#   http/   qchttp   libmicrohttpd transport and static files   (libmicrohttpd)
#   daemon/ qcdaemon routes, handlers, worker, metrics; qcard   (all of the above)
#   cli/             qcar and its benchmark                    (core, doc, sys)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET GLOBAL sqlite3)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd>=0.9.75)

add_subdirectory(sys)
add_subdirectory(doc)
add_subdirectory(store)
add_subdirectory(http)
add_subdirectory(daemon)
add_subdirectory(cli)
