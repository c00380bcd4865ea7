# canyon_server: the live server: epochs of all agents grouped by GNSS time, the collaborative pipeline, solutions and status (docs/live.md).
# DESIGN.md: the libraries above it (gnss ... dds); no scenarios (tools/ joins them).
file(GLOB CANYON_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_server ${CANYON_SERVER_SOURCES})
add_library(canyon::server ALIAS canyon_server)
target_include_directories(canyon_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(canyon_server PUBLIC canyon::dds canyon::collab canyon::gnss)
