// The ROS side of the strict configuration (cell_model/config_reader.h): a nodelet's private
// namespace as one YAML tree, whatever put it there (a rosparam-loaded file, <param> tags), and the
// log line every nodelet writes at start: the effective configuration and its hash.
#pragma once

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>

#include "cell_model/config_reader.h"

namespace safety_channel
{

/// An XmlRpc value (as the parameter server holds it) as a YAML node.
inline YAML::Node toYaml(XmlRpc::XmlRpcValue& v)
{
  switch (v.getType())
  {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray:
    {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i)
        seq.push_back(toYaml(v[i]));
      return seq;
    }
    case XmlRpc::XmlRpcValue::TypeStruct:
    {
      YAML::Node map(YAML::NodeType::Map);
      for (auto& kv : v)
        map[kv.first] = toYaml(kv.second);
      return map;
    }
    default:
      // Dates and binary values are no configuration: a node the reader refuses as a wrong type.
      return YAML::Node(YAML::NodeType::Map);
  }
}

/// A reader over the private namespace of `pnh`, for the nodelet `name`. Keys that the ROS tools
/// themselves read from a private namespace (diagnostic_updater's period) are allowed.
inline cell_model::ConfigReader privateConfig(const ros::NodeHandle& pnh, const std::string& name)
{
  XmlRpc::XmlRpcValue all;
  YAML::Node params(YAML::NodeType::Map);
  if (ros::param::get(pnh.getNamespace(), all) && all.getType() == XmlRpc::XmlRpcValue::TypeStruct)
    params = toYaml(all);
  cell_model::ConfigReader reader(params, name);
  reader.allow("diagnostic_period");
  return reader;
}

/// Refuses unknown keys (ConfigError), then logs the effective configuration and its hash.
inline void finishConfig(const cell_model::ConfigReader& reader)
{
  reader.finish();
  ROS_INFO("%s: configuration %s:\n%s", reader.source().c_str(), reader.hash().c_str(), reader.effectiveText().c_str());
}

/// For a node that reads its parameters in several places (the simulator, the latency probe):
/// refuses, naming it, every key of its private namespace not in `known` (ConfigError). Subtrees
/// are named by their top key.
inline void refuseUnknownParameters(const ros::NodeHandle& pnh, const std::string& name, std::initializer_list<const char*> known)
{
  cell_model::ConfigReader reader = privateConfig(pnh, name);
  for (const char* k : known)
    reader.allow(k);
  reader.finish();
}

}  // namespace safety_channel
