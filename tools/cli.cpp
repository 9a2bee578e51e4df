#include "tools/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>

namespace matchboost::cli {

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void ArgParser::option(std::string name, std::string value_name, std::string default_value, std::string help) {
  options_.push_back({std::move(name), std::move(value_name), std::move(default_value), std::move(help), false, false});
}

void ArgParser::positional(std::string name, std::string help) {
  if (required_positionals_ != positional_names_.size())
    throw std::logic_error("positional " + name + " declared after an optional one");
  positional_names_.emplace_back(std::move(name), std::move(help));
  ++required_positionals_;
}

void ArgParser::optional_positional(std::string name, std::string help) {
  positional_names_.emplace_back(std::move(name), std::move(help));
}

void ArgParser::flag(std::string name, std::string help) {
  options_.push_back({std::move(name), "", "", std::move(help), true, false});
}

ArgParser::Option* ArgParser::find(const std::string& name) {
  const auto it = std::find_if(options_.begin(), options_.end(), [&](const Option& o) { return o.name == name; });
  return it == options_.end() ? nullptr : &*it;
}

const ArgParser::Option& ArgParser::at(const std::string& name) const {
  const auto it = std::find_if(options_.begin(), options_.end(), [&](const Option& o) { return o.name == name; });
  if (it == options_.end()) throw std::logic_error("option --" + name + " was never declared");
  return *it;
}

bool ArgParser::parse(std::span<char* const> args, std::ostream& out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    if (arg == "--help" || arg == "-h") {
      print_help(out);
      return false;
    }
    if (arg.rfind("--", 0) != 0) {
      if (positionals_.size() >= positional_names_.size()) throw UsageError(command_ + ": unexpected argument '" + arg + "'");
      positionals_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    bool inline_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    Option* o = find(name);
    if (!o) throw UsageError(command_ + ": unknown option --" + name + " (see `matchboost " + command_ + " --help`)");
    if (o->is_flag) {
      if (inline_value) throw UsageError(command_ + ": --" + name + " takes no value");
      o->set = true;
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError(command_ + ": --" + name + " needs a value (" + o->value_name + ")");
      value = args[++i];
    }
    o->value = value;
    o->set = true;
  }
  if (positionals_.size() < required_positionals_)
    throw UsageError(command_ + ": missing " + positional_names_[positionals_.size()].first + " (see `matchboost " +
                     command_ + " --help`)");
  return true;
}

void ArgParser::print_help(std::ostream& out) const {
  out << "usage: matchboost " << command_;
  for (std::size_t i = 0; i < positional_names_.size(); ++i) {
    out << ' ';
    if (i == required_positionals_) out << '[';
    out << positional_names_[i].first;
  }
  if (positional_names_.size() > required_positionals_) out << ']';
  out << " [options]\n\n" << summary_ << "\n\n";
  if (!positional_names_.empty()) {
    out << "arguments:\n";
    for (const auto& p : positional_names_) out << std::left << std::setw(30) << ("  " + p.first) << ' ' << p.second << '\n';
    out << '\n';
  }
  out << "options:\n";
  for (const Option& o : options_) {
    std::string left = "  --" + o.name + (o.is_flag ? "" : " " + o.value_name);
    out << std::left << std::setw(30) << left << ' ' << o.help;
    if (!o.is_flag) out << " (default: " << (o.value.empty() ? "none" : o.value) << ")";
    out << '\n';
  }
  out << std::left << std::setw(30) << "  --help" << " show this help\n";
}

const std::string& ArgParser::get(const std::string& name) const { return at(name).value; }

int ArgParser::get_int(const std::string& name) const {
  const std::string& v = at(name).value;
  int result = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), result);
  if (ec != std::errc() || end != v.data() + v.size())
    throw UsageError(command_ + ": --" + name + " expects an integer, got '" + v + "'");
  return result;
}

double ArgParser::get_double(const std::string& name) const {
  const std::string& v = at(name).value;
  double result = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), result);
  if (ec != std::errc() || end != v.data() + v.size() || !std::isfinite(result))
    throw UsageError(command_ + ": --" + name + " expects a number, got '" + v + "'");
  return result;
}

std::size_t ArgParser::get_choice(const std::string& name, std::initializer_list<std::string_view> choices) const {
  const std::string& v = at(name).value;
  std::string listed;
  std::size_t index = 0;
  for (const std::string_view choice : choices) {
    if (v == choice) return index;
    listed += (index == 0 ? "" : index + 1 == choices.size() ? " or " : ", ") + std::string(choice);
    ++index;
  }
  throw UsageError(command_ + ": --" + name + " is " + listed + ", got '" + v + "'");
}

bool ArgParser::is_set(const std::string& flag_name) const { return at(flag_name).set; }

bool ArgParser::has(const std::string& name) const {
  return std::any_of(options_.begin(), options_.end(), [&](const Option& o) { return o.name == name; });
}

const std::string& ArgParser::positional_value(std::size_t index) const { return positionals_.at(index); }

void add_device_option(ArgParser& parser) {
  parser.option("device", "N|NAME", "", "Vulkan device: index or name substring; none picks the first GPU, else lavapipe");
}

std::vector<std::string> split_commas(const std::string& list) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  for (std::size_t end; (end = list.find(',', begin)) != std::string::npos; begin = end + 1)
    items.push_back(list.substr(begin, end - begin));
  items.push_back(list.substr(begin));
  return items;
}

}  // namespace matchboost::cli
