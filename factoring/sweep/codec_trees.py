"""Rebuilding a fitted scikit-learn ``DecisionTreeClassifier`` from its encoded parameters and node arrays.

Split out of :mod:`factoring.sweep.codec` because it is the one place the codec hands data to C code:
every node index, split feature and array shape is checked before scikit-learn's ``Tree`` sees the
arrays, so a crafted payload cannot make it read outside them. Anything malformed raises
:class:`CodecError`. scikit-learn is imported only when a tree is rebuilt.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from factoring.sweep.codec_format import CodecError


def _rebuild_tree(document: dict[str, Any]) -> Any:
    """A fitted ``DecisionTreeClassifier`` from its encoded parameters and node arrays, checked first."""
    from sklearn.tree import DecisionTreeClassifier
    from sklearn.tree._tree import NODE_DTYPE, TREE_LEAF, Tree

    expected = {
        "$tree",
        "attributes",
        "n_features",
        "n_classes",
        "n_outputs",
        "max_depth",
        "node_count",
        "nodes",
        "values",
    }
    if set(document) != expected:
        raise CodecError(f"$tree fields {sorted(document)}")
    attributes, nodes_doc = document["attributes"], document["nodes"]
    allowed = set(DecisionTreeClassifier().get_params()) | {
        "n_features_in_",
        "feature_names_in_",
        "n_outputs_",
        "classes_",
        "n_classes_",
        "max_features_",
    }
    if type(attributes) is not dict or not set(attributes) <= allowed:
        raise CodecError(
            f"tree attributes {sorted(attributes) if type(attributes) is dict else attributes!r}"
        )
    n_features, n_outputs, count = document["n_features"], document["n_outputs"], document["node_count"]
    n_classes, values = document["n_classes"], document["values"]
    if not all(type(n) is int and n >= 0 for n in (n_features, n_outputs, count, document["max_depth"])):
        raise CodecError("tree sizes must be non-negative integers")
    if type(nodes_doc) is not dict or set(nodes_doc) != set(NODE_DTYPE.names):
        raise CodecError("tree nodes must hold every node field")
    if (
        not isinstance(n_classes, np.ndarray)
        or n_classes.shape != (n_outputs,)
        or n_classes.dtype.kind not in "iu"
    ):
        raise CodecError("tree n_classes must be one integer per output")
    if (
        not isinstance(values, np.ndarray)
        or values.dtype != np.float64
        or values.ndim != 3
        or values.shape[:2] != (count, n_outputs)
    ):
        raise CodecError("tree values must be (nodes, outputs, classes)")
    if n_outputs and not (n_classes.min() >= 1 and n_classes.max() == values.shape[2]):
        raise CodecError("tree n_classes does not match its values")
    nodes = np.zeros(count, dtype=NODE_DTYPE)
    for field_name in NODE_DTYPE.names:
        column = nodes_doc[field_name]
        if (
            not isinstance(column, np.ndarray)
            or column.shape != (count,)
            or column.dtype != NODE_DTYPE[field_name]
        ):
            raise CodecError(f"tree node field {field_name!r} has the wrong type or length")
        nodes[field_name] = column
    index = np.arange(count)
    left, right, feature = nodes["left_child"], nodes["right_child"], nodes["feature"]
    leaf = left == TREE_LEAF
    if not np.array_equal(leaf, right == TREE_LEAF):
        raise CodecError("tree node with one child")
    inner = ~leaf
    if np.any(
        (left[inner] <= index[inner])
        | (left[inner] >= count)
        | (right[inner] <= index[inner])
        | (right[inner] >= count)
    ):
        raise CodecError("tree child index out of range")
    if np.any((feature[inner] < 0) | (feature[inner] >= n_features)):
        raise CodecError("tree split feature out of range")
    tree = Tree(n_features, n_classes.astype(np.intp), n_outputs)
    tree.__setstate__(
        {"max_depth": document["max_depth"], "node_count": count, "nodes": nodes, "values": values}
    )
    estimator = object.__new__(DecisionTreeClassifier)
    estimator.__dict__.update(attributes)
    estimator.tree_ = tree
    return estimator
