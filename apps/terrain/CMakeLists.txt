tarsus_app(tarsus-terrain SOURCES main.cpp)
target_link_libraries(tarsus-terrain PRIVATE tarsus::world CLI11::CLI11)
