# cairn_planning: traversability, coverage, exploration and autonomy modes (exploration issue).
add_library(cairn_planning INTERFACE)
target_link_libraries(cairn_planning INTERFACE cairn_core)
