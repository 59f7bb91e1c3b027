#pragma once
// Include in the one .cpp of a plugin library that declares its plugins:
//
//   RECEDE_PLUGIN(direct, (recede::PluginInfo{.kind = recede::Kind::kPlanner, .name = "direct",
//                         .version = "1.0.0", .description = "...",
//                         .properties = recede::Property::kDeterministic,
//                         .features = recede::features_of<DirectPlanner>(),
//                         .schema = &schema, .create = &create}))
//
// ID must be a C identifier unique within the library; the exported Boost.DLL alias is
// recede_plugin_ID (section "boostdll"), which the registry finds without loading the library.
#include <boost/dll/alias.hpp>

#include <recede/abi_layout.hpp>

#define RECEDE_PLUGIN(ID, INFO)                                              \
  namespace recede_plugin_detail_##ID {                                      \
    const ::recede::Descriptor* descriptor() {                               \
      static const ::recede::Descriptor d = ::recede::make_descriptor(INFO); \
      return &d;                                                             \
    }                                                                        \
  }                                                                          \
  BOOST_DLL_ALIAS(recede_plugin_detail_##ID::descriptor, recede_plugin_##ID)
