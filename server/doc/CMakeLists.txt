# doc/: the document layer, JSON <-> core structs. Shared by qcar and qcard.
add_library(qcdoc STATIC constraints.c evalreq.c jobspec.c objdoc.c points.c preset.c result.c ridedoc.c study.c)
target_include_directories(qcdoc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qcdoc PUBLIC qccore qcsys PkgConfig::JANSSON)
target_compile_definitions(qcdoc PUBLIC QCAR_VERSION="${PROJECT_VERSION}")
