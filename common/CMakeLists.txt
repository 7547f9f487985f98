# common: what every forage binary shares and nothing of the model: the exit
# codes, bounded reading of input files, safe writing of output files, inline JSON for the HTML pages, and the CLI11 command-line helpers.
find_package(CLI11 REQUIRED)
add_library(forage_common src/cli.cpp src/cli_docs.cpp src/json_writer.cpp src/output_file.cpp src/read_file.cpp)
add_library(forage::common ALIAS forage_common)
target_include_directories(forage_common PUBLIC include)
target_link_libraries(forage_common PUBLIC CLI11::CLI11 PRIVATE forage_warnings)
