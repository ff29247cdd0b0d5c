# tools: graspctl, the one command-line tool for operators and developers.
add_subdirectory(graspctl)
