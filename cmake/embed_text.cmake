# Embeds a text file in the build as a C++ string constant (configure time).
#
# forage_embed_text(INPUT OUTPUT SYMBOL) writes OUTPUT, a header fragment
# holding `inline constexpr char SYMBOL[] = R"...(TEXT)...";`, and reruns
# CMake whenever INPUT changes. INPUT must not contain the raw string's
# closing delimiter, `)forage_embed"`.
include(${CMAKE_CURRENT_LIST_DIR}/write_if_changed.cmake)

function(forage_embed_text input output symbol)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${input})
  file(READ ${input} text)
  string(FIND "${text}" ")forage_embed\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${input} contains the delimiter )forage_embed\" and cannot be embedded")
  endif()
  forage_write_if_changed(${output}
    "// Generated from ${input} by cmake/embed_text.cmake; edit that file.\ninline constexpr char ${symbol}[] = R\"forage_embed(${text})forage_embed\";\n"
    changed)
endfunction()
