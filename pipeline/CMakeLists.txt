# canyon_pipeline: the offline run of a scenario (`canyon run`, `canyon demo`, the benchmarks):
# its receivers simulated or read, the predicted error map, every epoch grouped as the live
# server groups them and solved with every method, the errors against the truth, and the
# run's files (results.csv, epochs.csv, report.md, .pos, figures, the map's folder); and what
# the live server shares with it (the scene, the map, the solver's options). docs/decisions/0010.
file(GLOB CANYON_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(canyon_pipeline ${CANYON_PIPELINE_SOURCES})
add_library(canyon::pipeline ALIAS canyon_pipeline)
target_include_directories(canyon_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(canyon_pipeline PUBLIC canyon::scenarios canyon::collab canyon::methods
                                             canyon::aiding canyon::plot canyon::gnss)
# The version in the .pos headers and the map's metadata.
target_compile_definitions(canyon_pipeline PRIVATE CANYON_VERSION="${PROJECT_VERSION}")
# The receivers are marked on a copy of the error map's PNG (the aiding writer has no hook for
# markers): OpenCV, already loaded by canyon::aiding and canyon::plot.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(canyon_pipeline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(canyon_pipeline PRIVATE ${OpenCV_LIBS})
