#include "synth/styles.h"

#include "core/error.h"

namespace troupe::synth {

std::string style_name(Style style) {
  switch (style) {
    case Style::kPop: return "pop";
    case Style::kHipHop: return "hiphop";
    case Style::kElectro: return "electro";
    case Style::kLatin: return "latin";
    case Style::kFunk: return "funk";
  }
  throw Error("unknown Troupe-Synth style");
}

Style parse_style(const std::string& name) {
  std::string valid;
  for (const auto style : kAllStyles) {
    if (style_name(style) == name) return style;
    valid += (valid.empty() ? "" : ", ") + style_name(style);
  }
  throw Error("unknown style '" + name + "' (expected one of " + valid + ")");
}

}  // namespace troupe::synth
