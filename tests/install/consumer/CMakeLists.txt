# A project that uses an installed featurelines, as a user's would (tests/install/install_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(featurelines_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(featurelines 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE featurelines::core)
