// safety_request: asks the safety manager for a reset, a start, a stop, an enter or a phase on the black channel
// (safety/request_telegram), signed with the cell's key, and prints the manager's answer (its
// event naming the request).
//
//   rosrun safety_manager safety_request reset [_key_file:=FILE] [--source TEXT]
//   rosrun safety_manager safety_request start      (an operator's start at the panel)
//   rosrun safety_manager safety_request enter      (an operator's request to enter the cabin)
//   rosrun safety_manager safety_request phase SO|QA|AF|FP|MF
//
// Exit 0 when accepted, 1 when refused, 2 on a usage error or when no answer came (timeout 5 s:
// no safety manager, or this node is not in its ~request_senders). The node is named
// /safety_request (the safety manager's default sender); __name:= gives it another.
#include <ros/ros.h>

#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyRequest.h>

#include <cstdio>
#include <random>

#include "safety_channel/ros_channel.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "safety_request");
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  args.erase(args.begin());
  std::string source = "safety_request";
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--source")
    {
      source = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      break;
    }
  cell_msgs::SafetyRequest r;
  if (args.size() == 1 && args[0] == "reset")
    r.request = cell_msgs::SafetyRequest::RESET;
  else if (args.size() == 1 && args[0] == "start")
    r.request = cell_msgs::SafetyRequest::START;
  else if (args.size() == 1 && args[0] == "stop")
    r.request = cell_msgs::SafetyRequest::STOP;
  else if (args.size() == 1 && args[0] == "enter")
    r.request = cell_msgs::SafetyRequest::ENTER;
  else if (args.size() == 2 && args[0] == "phase")
  {
    r.request = cell_msgs::SafetyRequest::SET_PHASE;
    r.phase = args[1];
  }
  else
  {
    std::fprintf(stderr, "usage: safety_request reset | start | stop | enter | phase SO|QA|AF|FP|MF [--source TEXT]\n");
    return 2;
  }
  ros::NodeHandle nh, pnh("~");
  if (!pnh.hasParam("key_file"))
  {
    const char* env = std::getenv("CELL_KEY_FILE");
    if (env)
      pnh.setParam("key_file", std::string(env));
  }
  safety_channel::Key key;
  try
  {
    key = safety_channel::loadKeyFromParam(pnh);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "safety_request: %s\n", e.what());
    return 2;
  }
  std::random_device rd;
  r.id = static_cast<std::uint32_t>(rd()) % 1000000u + 1u;
  r.source = source;
  const std::string tag = "request " + std::to_string(r.id) + " from " + ros::this_node::getName();
  int result = -1;
  std::string answer;
  ros::Subscriber events = nh.subscribe<cell_msgs::SafetyEvent>("safety/events", 100, [&](const cell_msgs::SafetyEventConstPtr& e) {
    if (e->cause.compare(0, tag.size(), tag) != 0)
      return;
    answer = e->cause;
    result = (e->cause.find("refused") != std::string::npos) ? 1 : 0;
  });
  safety_channel::TelegramPublisher<cell_msgs::SafetyRequest> tx;
  tx.start(nh, "safety/request_telegram", ros::this_node::getName(), key, "");
  const ros::SteadyTime deadline = ros::SteadyTime::now() + ros::WallDuration(5.0);
  bool sent = false;
  while (ros::ok() && ros::SteadyTime::now() < deadline && result < 0)
  {
    if (!sent && tx.ready() && events.getNumPublishers() > 0)
    {
      r.header.stamp = ros::Time::now();
      sent = tx.publish(r);
    }
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  if (result < 0)
  {
    std::fprintf(stderr, "safety_request: no answer within 5 s (%s)\n", sent ? "sent: is this node in the manager's ~request_senders?" : tx.status().c_str());
    return 2;
  }
  std::printf("%s\n", answer.c_str());
  return result;
}
