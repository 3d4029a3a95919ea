# A tiny downstream project: proves that an installed quadcage works with find_package.
cmake_minimum_required(VERSION 3.20)
project(quadcage_downstream CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(quadcage CONFIG REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE quadcage::export quadcage::subdiv quadcage::remesh)
add_executable(api_example api_example.cpp)   # the example of docs/api.md
target_link_libraries(api_example PRIVATE quadcage::quadcage)
