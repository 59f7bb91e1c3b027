recede_add_plugin(NAME scene_file SOURCES scene_file_plugin.cpp)
