# tests/firmware/seqdiag: acl.log -> sequence diagram (parser, selection, SVG)
# and `marca seqdiag` end to end on the hand-written Figure 8 sample log.
marca_add_gtest(marca_seqdiag_test
  SOURCES seqdiag_test.cpp
  LIBS marca::seqdiag)
if(TARGET marca_seqdiag_test)
  target_compile_definitions(marca_seqdiag_test PRIVATE SEQDIAG_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

if(TARGET marca)
  marca_add_gtest(marca_seqdiag_cli_test SOURCES seqdiag_cli_test.cpp LIBS)
  if(TARGET marca_seqdiag_cli_test)
    target_compile_definitions(marca_seqdiag_cli_test PRIVATE
      SEQDIAG_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      MARCA_PATH="$<TARGET_FILE:marca>")
    add_dependencies(marca_seqdiag_cli_test marca)
  endif()
  # A second opinion on well-formedness: Python's own XML parser reads the SVG.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND AND NOT MARCA_FAST_TESTS_ONLY)
    set(_svg ${CMAKE_CURRENT_BINARY_DIR}/figure8.svg)
    add_test(NAME SeqdiagFigure8Svg
      COMMAND $<TARGET_FILE:marca> seqdiag ${CMAKE_CURRENT_SOURCE_DIR}/data/figure8.acl.log -o ${_svg})
    set_tests_properties(SeqdiagFigure8Svg PROPERTIES FIXTURES_SETUP seqdiag_svg LABELS "seqdiag")
    add_test(NAME SeqdiagFigure8SvgParsesAsXml
      COMMAND ${Python3_EXECUTABLE} -c
        "import sys, xml.dom.minidom as m; d = m.parse(sys.argv[1]); sys.exit(0 if d.documentElement.tagName == 'svg' and d.getElementsByTagName('g') else 1)"
        ${_svg})
    set_tests_properties(SeqdiagFigure8SvgParsesAsXml PROPERTIES FIXTURES_REQUIRED seqdiag_svg LABELS "seqdiag")
  endif()
endif()
