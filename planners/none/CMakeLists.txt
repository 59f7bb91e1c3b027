recede_add_plugin(NAME none SOURCES none_planner.cpp)
