"""Where the optional reference data lives (test and benchmark use only; the engine never needs it)."""
import pathlib
import sysconfig


def example_robot_data_dir():
    """The robots directory of the `example-robot-data` wheel, or None when it is not installed."""
    paths = sysconfig.get_paths()
    for base in {paths["purelib"], paths["platlib"]}:
        p = pathlib.Path(base) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if p.is_dir():
            return p
    return None
