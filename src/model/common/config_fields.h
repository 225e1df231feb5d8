#pragma once
// A model config is written once, as a list of fields X(type, name, default):
//
//   #define TROUPE_EXAMPLE_CONFIG_FIELDS(X) X(int64_t, layers, 4) X(double, dropout, 0.1)
//   struct ExampleConfig { TROUPE_EXAMPLE_CONFIG_FIELDS(TROUPE_CONFIG_MEMBER) };
//   TROUPE_CONFIG_VISITOR(ExampleConfig, TROUPE_EXAMPLE_CONFIG_FIELDS)
//
// The struct's members and visit_config_fields(config, visit), which calls visit(name, field)
// for every field in order, both come from that one list. Checkpoints ("<key>.config.<name>"),
// config.json and model.json are written and read through the visitor (model/common/checkpoint.h),
// so a new field is one line in its list and every saved form picks it up.
#include <type_traits>

#define TROUPE_CONFIG_MEMBER(type, name, value) type name = value;
#define TROUPE_CONFIG_VISIT(type, name, value) visit(#name, config.name);

// visit_config_fields for Config, const or not, found by argument-dependent lookup.
#define TROUPE_CONFIG_VISITOR(Config, FIELDS)                                                               \
  template <class C, class Visit, class = std::enable_if_t<std::is_same_v<std::remove_const_t<C>, Config>>> \
  void visit_config_fields(C& config, Visit&& visit) {                                                      \
    FIELDS(TROUPE_CONFIG_VISIT)                                                                             \
  }
