"""Lists returned by the client: plain lists of dicts (as the server sends them) that also turn
into a pandas DataFrame when pandas is installed."""


class Records(list):
    """A list of dicts; to_dataframe() needs pandas (not a dependency of this package)."""

    def to_dataframe(self):
        try:
            import pandas
        except ImportError:
            raise ImportError("to_dataframe() needs pandas (pip install pandas); "
                              "the records themselves are plain dicts") from None
        return pandas.DataFrame(list(self))
