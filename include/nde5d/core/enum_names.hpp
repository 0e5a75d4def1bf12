#pragma once
// One table of names per enum, beside the enum: specialise
//
//   template <> struct nde5d::EnumNames<plan::BackFaces> {
//     static constexpr std::array<std::pair<plan::BackFaces, std::string_view>, 2> names{{
//         {plan::BackFaces::skip, "skip"}, {plan::BackFaces::keep, "keep"}}};
//   };
//
// and every to_string, from_string, job-file decoder, report encoder, flag
// help and docs table reads it, so a name is spelled once.

#include <optional>
#include <string>
#include <string_view>

namespace nde5d {

template <typename Enum>
struct EnumNames;  // specialised per enum: `static constexpr std::array<std::pair<Enum, sv>, N>
                   // names`

/// The name of `value`; every enumerator has one (a missing one is a bug).
template <typename Enum>
constexpr std::string_view enum_name(Enum value) {
  for (const auto& [v, name] : EnumNames<Enum>::names)
    if (v == value) return name;
  return "?";
}

/// The enumerator called `name`, if any.
template <typename Enum>
constexpr std::optional<Enum> enum_from_name(std::string_view name) {
  for (const auto& [v, n] : EnumNames<Enum>::names)
    if (n == name) return v;
  return std::nullopt;
}

/// "a | b | c", for messages and help.
template <typename Enum>
std::string enum_choices() {
  std::string out;
  for (const auto& [v, name] : EnumNames<Enum>::names) {
    (void)v;
    out += (out.empty() ? "" : " | ") + std::string(name);
  }
  return out;
}

}  // namespace nde5d
