"""Launch rotor_node on a preset.

    ros2 launch lmt_ros rotor.launch.py                       # config/default.yaml
    ros2 launch lmt_ros rotor.launch.py preset:=tiny namespace:=main_rotor
    ros2 launch lmt_ros rotor.launch.py preset:=/path/to/my_rotor.yaml clock_mode:=lockstep

``preset`` is a preset name (a file ``<name>.yaml`` in the package's installed
``config/``) or a path to a ``ros__parameters`` YAML file.  Its parameters are
passed to the node whatever node key the file uses (``rotor_node:``,
``/**/rotor_node:``, ``/**:``), so a preset also applies under a namespace.
"""
import os

import yaml

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _preset_path(preset: str) -> str:
    if preset.endswith((".yaml", ".yml")):
        return preset
    return os.path.join(get_package_share_directory("lmt_ros"), "config", preset + ".yaml")


def _preset_parameters(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f) or {}
    for value in data.values():
        if isinstance(value, dict) and isinstance(value.get("ros__parameters"), dict):
            return dict(value["ros__parameters"])
    raise RuntimeError(f"preset: {path} has no ros__parameters section")


def _rotor_node(context):
    preset = _preset_path(LaunchConfiguration("preset").perform(context))
    if not os.path.isfile(preset):
        raise RuntimeError(f"preset: {preset} does not exist")
    overrides = {
        "use_sim_time": LaunchConfiguration("use_sim_time").perform(context).lower()
        in ("true", "1", "yes"),
    }
    clock_mode = LaunchConfiguration("clock_mode").perform(context)
    if clock_mode:
        overrides["clock_mode"] = clock_mode
    return [Node(
        package="lmt_ros",
        executable="rotor_node",
        name="rotor_node",
        namespace=LaunchConfiguration("namespace").perform(context),
        parameters=[_preset_parameters(preset), overrides],
        ros_arguments=["--log-level", LaunchConfiguration("log_level").perform(context)],
        output="screen",
        emulate_tty=True,
    )]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("preset", default_value="default",
                              description="preset name in lmt_ros/config, or a YAML path"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of the node and its topics"),
        DeclareLaunchArgument("clock_mode", default_value="",
                              description="realtime or lockstep; empty = the preset's"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="follow /clock instead of the wall clock"),
        DeclareLaunchArgument("log_level", default_value="info",
                              description="rotor_node log level"),
        OpaqueFunction(function=_rotor_node),
    ])
