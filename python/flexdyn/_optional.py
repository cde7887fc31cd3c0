"""Optional dependencies: the core needs only numpy; the rest come with extras (pyproject.toml)."""
import importlib

#: the extra that installs each optional module
EXTRAS = {
    "pandas": "sweep",
    "dask": "sweep",
    "distributed": "sweep",
    "cloudpickle": "sweep",
    "tqdm": "sweep",
    "meshcat": "viz",
    "umsgpack": "viz",
    "matplotlib": "plots",
}


def require(module, purpose):
    """Imports `module` or raises ImportError naming the extra that installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        top = module.split(".")[0]
        extra = EXTRAS.get(top, "all")
        raise ImportError(f"{purpose} needs the Python package '{top}', which is not installed: "
                          f"pip install 'flexdyn[{extra}]' (or pip install {top})") from e


def available(module):
    """True when `module` imports."""
    try:
        importlib.import_module(module)
        return True
    except ImportError:
        return False
