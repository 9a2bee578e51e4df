#pragma once
// Command-line parsing for matchboost's subcommands: named options with defaults that
// `--help` lists, flags, and positional arguments.

#include <initializer_list>
#include <ostream>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace matchboost::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);

  void option(std::string name, std::string value_name, std::string default_value, std::string help);
  void flag(std::string name, std::string help);
  // A required positional argument, in declaration order (e.g. LEFT RIGHT).
  void positional(std::string name, std::string help);
  // An optional one, declared after every required one (shown in [brackets]).
  void optional_positional(std::string name, std::string help);

  // Parses `args` (without the program and subcommand names). Returns false when
  // --help was given (the help text is then written to `out`); throws UsageError on
  // an unknown option, a missing value or an unexpected positional argument.
  bool parse(std::span<char* const> args, std::ostream& out);
  void print_help(std::ostream& out) const;

  const std::string& get(const std::string& name) const;
  int get_int(const std::string& name) const;  // throws UsageError if not an integer
  double get_double(const std::string& name) const;  // throws UsageError if not a finite number
  // The index of the option's value in `choices`; throws UsageError naming them all
  // when it is none of them.
  std::size_t get_choice(const std::string& name, std::initializer_list<std::string_view> choices) const;
  bool is_set(const std::string& flag_name) const;
  bool has(const std::string& name) const;  // whether the command defines the option
  const std::string& positional_value(std::size_t index) const;
  std::size_t positional_count() const { return positionals_.size(); }  // given on the command line
  const std::string& command() const { return command_; }

 private:
  struct Option {
    std::string name, value_name, value, help;
    bool is_flag = false;
    bool set = false;
  };
  Option* find(const std::string& name);
  const Option& at(const std::string& name) const;

  std::string command_, summary_;
  std::vector<Option> options_;
  std::vector<std::pair<std::string, std::string>> positional_names_;  // name, help
  std::size_t required_positionals_ = 0;
  std::vector<std::string> positionals_;
};

// The items of a comma-separated option value, empty ones included ("a,,b" -> a, "", b;
// "" -> one empty item): each caller decides whether an empty item is an error.
std::vector<std::string> split_commas(const std::string& list);

// The `--device N|NAME` option every command that uses Vulkan takes.
void add_device_option(ArgParser& parser);

}  // namespace matchboost::cli
