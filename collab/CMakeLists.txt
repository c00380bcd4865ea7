# canyon_collab: collaborative positioning across receivers (layer one per receiver, CP-3DMA and
# CP-DD2CC with the inter-receiver double differences of canyon::gnss and the error maps and
# shadow matching of canyon::aiding; the factor graphs of canyon::fusion as the layer one of
# moving receivers); what each method gives per receiver epoch (method_fix.h, the vocabulary of
# canyon::methods). DESIGN.md: gnss, aiding, fusion.
file(GLOB CANYON_COLLAB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_collab ${CANYON_COLLAB_SOURCES})
add_library(canyon::collab ALIAS canyon_collab)
target_include_directories(canyon_collab PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(canyon_collab PUBLIC canyon::gnss canyon::methods canyon::aiding
                                            canyon::fusion canyon::raytrace)
