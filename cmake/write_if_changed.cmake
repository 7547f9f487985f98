# forage_write_if_changed(PATH CONTENT CHANGED_VAR): writes CONTENT to PATH
# only when it differs from what PATH holds, so that files depending on a
# generated header do not rebuild for nothing; sets CHANGED_VAR (in the
# caller's scope) to whether it wrote. Usable from scripts (cmake -P) too.
function(forage_write_if_changed path content changed_var)
  if(EXISTS ${path})
    file(READ ${path} old)
    if(old STREQUAL content)
      set(${changed_var} FALSE PARENT_SCOPE)
      return()
    endif()
  endif()
  file(WRITE ${path} "${content}")
  set(${changed_var} TRUE PARENT_SCOPE)
endfunction()
