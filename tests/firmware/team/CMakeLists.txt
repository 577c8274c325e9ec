# firmware/team: the MARCA team as marca-fw hosts it (team::ChairTeam).
marca_add_gtest(marca_chair_team_test SOURCES chair_team_test.cpp LIBS marca::team LABELS tsan)
if(TARGET marca_chair_team_test)
  target_compile_definitions(marca_chair_team_test PRIVATE MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
