# rdip_idl(NAME <name> FILE <file.idl> [FASTDDS] [CYCLONE])
# Generates the IDL file's types at build time, never committed, into one library target per
# vendor: rdip::idl_<name>_fastdds (fastddsgen, no -typeobject: ../shared/notes/dds.md) and
# rdip::idl_<name>_cyclone (idlc, default extensibility final). Headers are included as
# "fastdds/<file>.h", "fastdds/<file>PubSubTypes.h" and "cyclone/<file>.h".
set(RDIP_IDL_GEN_DIR ${PROJECT_BINARY_DIR}/idl_gen)
find_program(RDIP_IDLC idlc REQUIRED)
find_program(RDIP_FASTDDSGEN fastddsgen REQUIRED)

function(rdip_idl)
  cmake_parse_arguments(ARG "FASTDDS;CYCLONE" "NAME;FILE" "" ${ARGN})
  get_filename_component(idl ${ARG_FILE} ABSOLUTE)
  get_filename_component(base ${idl} NAME_WE)
  if(ARG_FASTDDS)
    set(out ${RDIP_IDL_GEN_DIR}/fastdds)
    set(srcs ${out}/${base}.cxx ${out}/${base}PubSubTypes.cxx)
    add_custom_command(
      OUTPUT ${srcs} ${out}/${base}.h ${out}/${base}PubSubTypes.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${RDIP_FASTDDSGEN} -replace -d ${out} ${idl}
      DEPENDS ${idl}
      COMMENT "fastddsgen ${base}.idl"
      VERBATIM)
    set(t rdip_idl_${ARG_NAME}_fastdds)
    add_library(${t} STATIC ${srcs})
    add_library(rdip::idl_${ARG_NAME}_fastdds ALIAS ${t})
    target_include_directories(${t} SYSTEM PUBLIC ${RDIP_IDL_GEN_DIR})
    target_link_libraries(${t} PUBLIC fastrtps fastcdr)
    target_compile_options(${t} PRIVATE -w)  # generated code
    set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  if(ARG_CYCLONE)
    set(t rdip_idl_${ARG_NAME}_cyclone)
    set(out ${RDIP_IDL_GEN_DIR}/cyclone)
    file(MAKE_DIRECTORY ${out})
    add_custom_command(
      OUTPUT ${out}/${base}.c ${out}/${base}.h
      COMMAND ${RDIP_IDLC} -x final -o ${out} ${idl}
      DEPENDS ${idl}
      COMMENT "idlc ${base}.idl"
      VERBATIM)
    add_library(${t} STATIC ${out}/${base}.c)
    add_library(rdip::idl_${ARG_NAME}_cyclone ALIAS ${t})
    set_source_files_properties(${out}/${base}.c PROPERTIES LANGUAGE C)
    target_include_directories(${t} SYSTEM PUBLIC ${RDIP_IDL_GEN_DIR})
    target_link_libraries(${t} PUBLIC CycloneDDS::ddsc)
  endif()
endfunction()
