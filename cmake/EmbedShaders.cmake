# Embeds shaders/*.glsl into the binary so `lapar` finds them from any working directory.
# Each file becomes an entry {"name.glsl", "source"} in a table looked up by render/shader_library.
set(LAPAR_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_shaders_script.cmake)

function(lapar_embed_shaders output)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} "-DINPUTS=${ARGN}" -P ${LAPAR_EMBED_SCRIPT}
    DEPENDS ${ARGN} ${LAPAR_EMBED_SCRIPT}
    COMMENT "Embedding shaders"
    VERBATIM)
endfunction()
