// THC's tasks by name, and the stack a UAV runs: an ordered list of them, highest priority
// first (docs/model.md, "THC"). The paper's order is the default; a configuration may reorder
// the tasks (`thc/task_order`) and a variant drops some.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sightline::thc {

/// The tasks; ThcOutput::task is indexed by them.
enum class TaskId : int { kCollision = 0, kDistance, kLos, kReach };
inline constexpr int kTaskCount = 4;
constexpr int index(TaskId task) { return static_cast<int>(task); }

/// One row of the task table: the name that configurations, variants and diagnostics use.
struct TaskInfo {
  TaskId id;
  const char* name;
  const char* what;
};
inline constexpr std::array<TaskInfo, kTaskCount> kTaskTable = {{
    {TaskId::kCollision, "collision", "Task 1: collision avoidance (obstacles, other UAVs, walls)"},
    {TaskId::kDistance, "distance", "Task 2: distance keeping to the main UAV"},
    {TaskId::kLos, "los", "Task 3: LoS obstacle avoidance"},
    {TaskId::kReach, "reach", "Task 4: reaching the goal (PIC or PID)"},
}};

const char* to_string(TaskId task);
std::optional<TaskId> parse_task(const std::string& name);
/// The table's names in its order, and joined for messages: "collision, distance, los, reach".
std::vector<std::string> task_name_list();
std::string task_names();

/// An ordered list of distinct tasks, highest priority first.
using TaskStack = std::vector<TaskId>;

/// The paper's order: collision, distance, los, reach.
TaskStack paper_task_order();
/// `stack` without the tasks in `off`, the order of the rest kept.
TaskStack without(const TaskStack& stack, const std::vector<TaskId>& off);
bool contains(const TaskStack& stack, TaskId task);
/// Throws InputError "<field>: task '<name>' given twice" when a task repeats.
void validate_stack(const TaskStack& stack, const std::string& field);

}  // namespace sightline::thc
