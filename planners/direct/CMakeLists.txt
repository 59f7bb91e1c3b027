recede_add_plugin(NAME direct SOURCES direct_planner.cpp)
