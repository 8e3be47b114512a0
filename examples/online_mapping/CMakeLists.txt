# A program built on an installed stepmap, as a user's own project would be:
#   cmake -S examples/online_mapping -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B
# It sees stepmap only through PREFIX (find_package), never the source or build tree.
cmake_minimum_required(VERSION 3.22)
project(online_mapping LANGUAGES CXX)

find_package(stepmap 0.1 REQUIRED)

add_executable(online_mapping online_mapping.cpp)
target_link_libraries(online_mapping PRIVATE stepmap::mapping stepmap::localize stepmap::loop
                                             stepmap::planner)
