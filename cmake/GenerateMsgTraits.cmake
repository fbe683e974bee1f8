# Generates tentacle/transport/msg_traits.h from the IDL: MsgTraits<T> (T's generated
# PubSubType) for every struct of module tentacle::msg that carries a `Header header` member, i.e.
# every type a topic can carry. Run at build time by idl/CMakeLists.txt:
#   cmake -DOUTPUT=<header> -DIDL_FILES=<a.idl;b.idl;...> -P GenerateMsgTraits.cmake
# so adding a message to an .idl file needs no hand edit in the transport.
if(NOT OUTPUT OR NOT IDL_FILES)
  message(FATAL_ERROR "GenerateMsgTraits.cmake needs -DOUTPUT=... and -DIDL_FILES=...")
endif()

set(includes "")
set(traits "")
set(count 0)
foreach(idl ${IDL_FILES})
  file(READ ${idl} text)
  string(REGEX REPLACE "//[^\n]*" "" text "${text}")
  string(REGEX REPLACE "/\\*([^*]|\\*+[^*/])*\\*+/" "" text "${text}")
  # Semicolons and brackets would split or glue CMake list elements.
  string(REPLACE ";" "<semi>" text "${text}")
  string(REPLACE "[" "<lb>" text "${text}")
  string(REPLACE "]" "<rb>" text "${text}")
  string(REGEX MATCHALL "struct[ \t\r\n]+[A-Za-z_][A-Za-z0-9_]*[ \t\r\n]*{[^}]*}" structs "${text}")
  set(topic_types "")
  foreach(struct ${structs})
    if(struct MATCHES "({|<semi>)[ \t\r\n]*Header[ \t\r\n]+header[ \t\r\n]*<semi>")
      string(REGEX REPLACE "^struct[ \t\r\n]+([A-Za-z_][A-Za-z0-9_]*).*" "\\1" name "${struct}")
      list(APPEND topic_types ${name})
    endif()
  endforeach()
  if(NOT topic_types)
    continue()
  endif()
  if(NOT text MATCHES "module[ \t\r\n]+tentacle[ \t\r\n]*{[ \t\r\n]*module[ \t\r\n]+msg[ \t\r\n]*{")
    message(FATAL_ERROR "${idl}: topic types must be in module tentacle { module msg { ... } }")
  endif()
  get_filename_component(base ${idl} NAME_WE)
  string(APPEND includes "#include \"${base}PubSubTypes.h\"\n")
  foreach(name ${topic_types})
    string(APPEND traits "template <>\nstruct MsgTraits<msg::${name}> {\n"
                         "  using PubSubType = msg::${name}PubSubType;\n};\n")
    math(EXPR count "${count} + 1")
  endforeach()
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "no struct with a `Header header` member in ${IDL_FILES}")
endif()

file(WRITE ${OUTPUT}.tmp
"// Generated at build time by cmake/GenerateMsgTraits.cmake from idl/*.idl: do not edit.
// Maps every IDL type that carries a Header (${count} of them) to its generated PubSubType.
#pragma once

${includes}
namespace tentacle::transport {

/// Defined for topic types only: a Writer or Reader of any other type does not compile.
template <class T>
struct MsgTraits;

${traits}
}  // namespace tentacle::transport
")
# Only a changed header is rewritten, so an IDL comment edit recompiles nothing through it.
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
