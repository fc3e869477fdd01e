find_package(nlohmann_json 3 REQUIRED)

tarsus_app(tarsus-ik-bench SOURCES main.cpp)
target_link_libraries(tarsus-ik-bench PRIVATE tarsus::ik CLI11::CLI11 nlohmann_json::nlohmann_json)
