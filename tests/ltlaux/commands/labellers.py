"""Labellers that misbehave, for the command line's tests."""


def raises(obs, info):
    raise KeyError("colour")


def ints(obs, info):
    return {1, 2}


def nothing(obs, info):
    return None


def one(obs):
    return frozenset()
