# canyon_sim: constellation synthesis, signal and receiver models, measurement generation.
file(GLOB CANYON_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_sim ${CANYON_SIM_SOURCES})
add_library(canyon::sim ALIAS canyon_sim)
target_include_directories(canyon_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(canyon_sim PUBLIC canyon::gnss canyon::raytrace canyon::citymodels
                                 PRIVATE canyon::parallel)
