// The schema text MCAP's `omgidl` encoding wants for one type: the type's
// struct and every struct and enum it depends on, each as the IDL file
// writes it (its comments included), dependencies first, inside the
// modules that hold them. A reader that knows only this text decodes the
// type's CDR (docs/recording.md, "Schemas").
#pragma once

#include <string>
#include <string_view>

#include "afeis/common/result.hpp"

namespace afeis::recording {

// `type` is the scoped name ("afeis::msg::GestureFrame"). Handles what our
// IDL uses: modules, structs, enums, comments. Error: no struct of that name,
// or an unbalanced brace (naming the line).
Result<std::string> idl_schema(std::string_view idl, const std::string& type);

}  // namespace afeis::recording
