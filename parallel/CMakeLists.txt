# canyon_parallel: the one parallel loop of the libraries (ParallelFor over oneTBB; docs/decisions/
# 0013-one-parallel-loop.md). Header only; TBB is Debian's libtbb-dev (Embree's own dependency).
find_package(TBB REQUIRED)
add_library(canyon_parallel INTERFACE)
add_library(canyon::parallel ALIAS canyon_parallel)
target_include_directories(canyon_parallel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(canyon_parallel INTERFACE TBB::tbb)
