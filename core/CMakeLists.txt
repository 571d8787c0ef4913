# core/: the numerics. Links libm only; the compiler enforces the boundary.
file(GLOB QCAR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(qccore STATIC ${QCAR_CORE_SOURCES})
target_include_directories(qccore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qccore PUBLIC m)
# The simulation kernels (time domain, spectral): full optimisation and FMA
# contraction (their x86-64-v3/v4 clones use FMA; see model.c).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/model.c ${CMAKE_CURRENT_SOURCE_DIR}/spectral.c
                            PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=fast")
