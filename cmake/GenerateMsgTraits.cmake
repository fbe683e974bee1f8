# Generates, from the IDL, the two tables every topic needs:
#  - tentacle/transport/msg_traits.h: MsgTraits<T> (T's generated PubSubType) for every struct of
#    module tentacle::msg that carries a `Header header` member, i.e. every type a topic can
#    carry, and TopicTypes, the list of them;
#  - tentacle/msg/topic_catalog.h (CATALOG, plain data, no DDS): every topic named in an IDL
#    file's opening comment (`// Topic "tentacle/emg/raw"  type EmgFrame`) with its type's fully
#    qualified name and, as its schema, the IDL text of the type's file with every include
#    resolved (inlined once), the MCAP `omgidl` schema encoding.
# A struct with a Header but no Topic line, or a Topic line naming no such struct, is an error,
# so a new topic cannot be left out of the recorder. Run at build time by idl/CMakeLists.txt:
#   cmake -DOUTPUT=<header> -DCATALOG=<header> -DIDL_FILES=<a.idl;b.idl;...> -P GenerateMsgTraits.cmake
# so adding a message to an .idl file needs no hand edit in the transport.
if(NOT OUTPUT OR NOT CATALOG OR NOT IDL_FILES)
  message(FATAL_ERROR
          "GenerateMsgTraits.cmake needs -DOUTPUT=... -DCATALOG=... and -DIDL_FILES=...")
endif()

# `text_out`: the file at `path` with its includes replaced by their (resolved) text; a file
# already in `seen_in` (included before) is not inlined again. `seen_out`: seen_in plus what this
# inlined.
function(resolve_idl path seen_in text_out seen_out)
  set(seen ${seen_in})
  list(APPEND seen ${path})
  file(READ ${path} text)
  get_filename_component(dir ${path} DIRECTORY)
  string(REGEX MATCHALL "#include[ \t]+\"[^\"]+\"" includes "${text}")
  foreach(include ${includes})
    string(REGEX REPLACE "#include[ \t]+\"([^\"]+)\"" "\\1" name "${include}")
    set(include_path ${dir}/${name})
    if(NOT EXISTS ${include_path})
      message(FATAL_ERROR "${path}: ${include}: no such file ${include_path}")
    endif()
    list(FIND seen ${include_path} found)
    if(found EQUAL -1)
      resolve_idl(${include_path} "${seen}" included seen)
      set(included "// ---- ${name} (inlined) ----\n${included}// ---- end of ${name} ----\n")
    else()
      set(included "// ${name}: inlined above\n")
    endif()
    string(REPLACE "${include}" "${included}" text "${text}")
  endforeach()
  set(${text_out} "${text}" PARENT_SCOPE)
  set(${seen_out} "${seen}" PARENT_SCOPE)
endfunction()

set(includes "")
set(register_decls "")
set(traits "")
set(type_list "")
set(schemas "")
set(catalog_entries "")
set(all_topics "")
set(count 0)
set(topic_count 0)
foreach(idl ${IDL_FILES})
  file(READ ${idl} text)
  # The topics, from the opening comment (before comments are stripped below).
  string(REGEX MATCHALL "Topic \"[^\"]+\"[ \t]+type[ \t]+[A-Za-z_][A-Za-z0-9_]*" topic_lines
         "${text}")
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
  # ${base}TypeObject.h opens `using namespace eprosima::fastrtps::types` at global scope (which
  # breaks protobuf's headers after it): only its registration function is declared here.
  string(APPEND register_decls "void register${base}Types();  // ${base}TypeObject.h\n")
  foreach(name ${topic_types})
    # The type objects of the whole file are registered at once (fastddsgen -typeobject).
    string(APPEND traits "template <>\nstruct MsgTraits<msg::${name}> {\n"
                         "  using PubSubType = msg::${name}PubSubType;\n"
                         "  static void RegisterTypeObjects() { ::register${base}Types(); }\n};\n")
    if(type_list)
      string(APPEND type_list ", ")
    endif()
    string(APPEND type_list "msg::${name}")
    math(EXPR count "${count} + 1")
  endforeach()

  # The catalog: the file's topics, checked against its topic types.
  set(listed "")
  string(SUBSTRING ${base} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${base} 1 -1 rest)
  set(schema_name "k${first}${rest}Idl")
  foreach(line ${topic_lines})
    string(REGEX REPLACE "^Topic \"([^\"]+)\".*" "\\1" topic "${line}")
    string(REGEX REPLACE ".*type[ \t]+([A-Za-z0-9_]+)$" "\\1" type "${line}")
    list(FIND topic_types ${type} found)
    if(found EQUAL -1)
      message(FATAL_ERROR "${idl}: Topic \"${topic}\" names type ${type}, which is no struct "
                          "with a `Header header` member in this file")
    endif()
    list(FIND all_topics ${topic} dup)
    if(NOT dup EQUAL -1)
      message(FATAL_ERROR "${idl}: Topic \"${topic}\" is listed twice")
    endif()
    list(APPEND all_topics ${topic})
    list(APPEND listed ${type})
    string(APPEND catalog_entries
           "    {\"${topic}\", \"tentacle::msg::${type}\", idl_text::${schema_name}},\n")
    math(EXPR topic_count "${topic_count} + 1")
  endforeach()
  foreach(name ${topic_types})
    list(FIND listed ${name} found)
    if(found EQUAL -1)
      message(FATAL_ERROR "${idl}: struct ${name} carries a Header but no topic names it: add "
                          "`// Topic \"<name>\"  type ${name}` to the file's opening comment")
    endif()
  endforeach()
  resolve_idl(${idl} "" schema seen)
  if(schema MATCHES "\\)tentacle_idl\"")
    message(FATAL_ERROR "${idl}: contains the raw-string delimiter )tentacle_idl\"")
  endif()
  string(APPEND schemas
         "inline constexpr std::string_view ${schema_name} = R\"tentacle_idl(${schema})tentacle_idl\";\n")
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "no struct with a `Header header` member in ${IDL_FILES}")
endif()

file(WRITE ${OUTPUT}.tmp
"// Generated at build time by cmake/GenerateMsgTraits.cmake from idl/*.idl: do not edit.
// Maps every IDL type that carries a Header (${count} of them) to its generated PubSubType.
#pragma once

#include <tuple>

${includes}
// The type objects of each IDL file (fastddsgen -typeobject), registered with Fast DDS's factory.
${register_decls}
namespace tentacle::transport {

/// Defined for topic types only: a Writer or Reader of any other type does not compile.
template <class T>
struct MsgTraits;

${traits}
/// Every topic type (for tables built over all of them).
using TopicTypes = std::tuple<${type_list}>;

}  // namespace tentacle::transport
")
# Only a changed header is rewritten, so an IDL comment edit recompiles nothing through it.
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)

file(WRITE ${CATALOG}.tmp
"// Generated at build time by cmake/GenerateMsgTraits.cmake from idl/*.idl: do not edit.
// Every topic (${topic_count}) with its type and the type's schema: the IDL text of its file with
// the includes inlined (MCAP schema encoding `omgidl`, named by the fully qualified type name).
// Plain data, no DDS.
#pragma once

#include <array>
#include <string_view>

namespace tentacle::msg {

struct TopicSchema {
  std::string_view topic;      ///< e.g. \"tentacle/emg/raw\"
  std::string_view type_name;  ///< fully qualified, e.g. \"tentacle::msg::EmgFrame\"
  std::string_view idl;        ///< omgidl text that defines type_name, includes resolved
};

namespace idl_text {
${schemas}}  // namespace idl_text

/// Every topic of idl/, in the order of the IDL files.
inline constexpr std::array<TopicSchema, ${topic_count}> kTopicCatalog{{
${catalog_entries}}};

}  // namespace tentacle::msg
")
file(COPY_FILE ${CATALOG}.tmp ${CATALOG} ONLY_IF_DIFFERENT)
file(REMOVE ${CATALOG}.tmp)
