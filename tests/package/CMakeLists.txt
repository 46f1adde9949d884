# A consumer of the installed qbal package: find_package(qbal) and link qbal::qbal.
cmake_minimum_required(VERSION 3.25)
project(qbal_package_consumer LANGUAGES CXX)
find_package(qbal 0.1 REQUIRED CONFIG)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE qbal::qbal)
