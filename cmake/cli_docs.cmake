# Man pages (each binary's --man-page) and bash completion files (each
# binary's --bash-completion), generated at build time into build/share/ so
# that they always match the binaries; installed with them.
function(forage_cli_docs)
  set(outputs "")
  foreach(tool forage-master forage-worker forage-sim)
    set(completion ${CMAKE_BINARY_DIR}/share/bash-completion/completions/${tool})
    add_custom_command(
      OUTPUT ${completion}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/bash-completion/completions
      COMMAND sh -c "\"$1\" --bash-completion > \"$2\"" sh $<TARGET_FILE:${tool}> ${completion}
      DEPENDS ${tool}
      COMMENT "Writing the bash completion of ${tool}"
      VERBATIM)
    list(APPEND outputs ${completion})
    set(page ${CMAKE_BINARY_DIR}/share/man/man1/${tool}.1)
    add_custom_command(
      OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/man/man1
      COMMAND sh -c "\"$1\" --man-page > \"$2\"" sh $<TARGET_FILE:${tool}> ${page}
      DEPENDS ${tool}
      COMMENT "Writing the man page of ${tool}"
      VERBATIM)
    list(APPEND outputs ${page})
  endforeach()
  add_custom_target(forage_cli_docs ALL DEPENDS ${outputs})
  install(DIRECTORY ${CMAKE_BINARY_DIR}/share/ DESTINATION share)
endfunction()
