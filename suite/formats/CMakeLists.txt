# Floor formats: the files the suite reads and writes (scene files, the JSON
# pieces of summaries, configuration dumps, LAMMPS data and decks).
add_library(shearbench_formats configuration_dump.cpp json_output.cpp lammps_export.cpp numeric_csv.cpp run_files.cpp
                               scene_file.cpp)
target_include_directories(shearbench_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_formats PUBLIC shearbench_analysis nlohmann_json::nlohmann_json
                                         PRIVATE shearbench_build_info tomlplusplus::tomlplusplus shearbench_options)
