# http/: the libmicrohttpd transport and static files. Knows no route names
# and no store.
add_library(qchttp STATIC http.c static.c)
target_include_directories(qchttp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qchttp PUBLIC qcsys PkgConfig::MHD PkgConfig::JANSSON)
