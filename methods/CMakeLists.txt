# canyon_methods: the vocabulary of what canyon reports per receiver epoch: the positioning
# methods (one table: names, meanings, which need a factor graph, which are collaborative) and
# a method's fix. The offline runner, the live server and the DDS messages share it; gnss only,
# so that the transport layer converts solutions without the solver (docs/decisions/0011).
file(GLOB CANYON_METHODS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_methods ${CANYON_METHODS_SOURCES})
add_library(canyon::methods ALIAS canyon_methods)
target_include_directories(canyon_methods PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(canyon_methods PUBLIC canyon::gnss)
