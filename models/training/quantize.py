"""ONNX weight storage shared by the shipped models' exports (text encoder, generator): int8
weights with fp32 arithmetic, so files fit the extension's size budget. Needs onnx (training
environment), not torch."""
import numpy as np


def quantize_weights_int8(src, dst, min_size=4096, keep=()):
    """Weight-only int8: each 2-D weight is stored as int8 with one fp32 scale per output channel
    (MatMul: per column; embedding tables: per row) and rebuilt by Cast + Mul, which onnxruntime
    constant-folds when the session loads. The file is int8-sized; the arithmetic stays fp32,
    so agreement with the original is near exact and no activation is quantised (a vector
    cannot depend on the other rows of its batch).

    keep: shapes (rows, cols) of MatMul weights left fp32 (where the error would land straight
    on the output, e.g. a network's input and output projections)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper
    model = onnx.load(str(src))
    graph = model.graph
    keep = {tuple(s) for s in keep}
    consumers = {}
    for node in graph.node:
        for k, name in enumerate(node.input):
            consumers.setdefault(name, set()).add((node.op_type, k))
    kept, nodes = [], []
    for init in graph.initializer:
        use = consumers.get(init.name, set())
        w = numpy_helper.to_array(init)
        if w.ndim != 2 or w.size < min_size or w.dtype != np.float32 or w.shape in keep or not (
                use <= {("MatMul", 1)} or use <= {("Gather", 0)}):
            kept.append(init)
            continue
        axis = 0 if use <= {("MatMul", 1)} else 1     # reduce over the input dimension
        scale = np.maximum(np.abs(w).max(axis=axis, keepdims=True), 1e-12) / 127.0
        q = np.clip(np.rint(w / scale), -127, 127).astype(np.int8)
        kept += [numpy_helper.from_array(q, init.name + "_int8"),
                 numpy_helper.from_array(scale.astype(np.float32), init.name + "_scale")]
        nodes += [helper.make_node("Cast", [init.name + "_int8"], [init.name + "_f"],
                                   to=TensorProto.FLOAT),
                  helper.make_node("Mul", [init.name + "_f", init.name + "_scale"], [init.name])]
    del graph.initializer[:]
    graph.initializer.extend(kept)
    rest = list(graph.node)
    del graph.node[:]
    graph.node.extend(nodes + rest)
    onnx.checker.check_model(model)
    onnx.save(model, str(dst))
