//! ONNX export of a [`Policy`]: the deterministic action as a self-contained ONNX model.
//!
//! The model has one input `obs` (`float32`, shape `[N, obs_dim]`, `N` a symbolic batch size)
//! and one output `action` (`float32`, `[N, act_dim]`). With a normalizer the graph starts with
//! `Sub(obs, norm_mean)`, `Mul(., norm_inv_std)`, `Clip(., -clip, clip)`; then each hidden layer is
//! `MatMul(., W) -> Add(., b) -> Tanh | Relu`, the output layer `MatMul -> Add`, and the head
//! `Slice` (the first `act_dim` columns, the mean) `-> Tanh`. Weights are stored row-major as
//! `[n_in, n_out]` `float32` initializers (`raw_data`); `norm_inv_std = 1 / sqrt(m2 / count +
//! 1e-8)` and `norm_mean` are computed in `f64` and rounded to `f32` (the Rust policy normalizes in
//! `f64`, so the two differ by `f32` rounding). IR version [`IR_VERSION`], default-domain opset
//! [`OPSET`].
//!
//! The protobuf messages (`ModelProto`, `GraphProto`, `NodeProto`, `TensorProto`,
//! `ValueInfoProto` and the type/shape messages) are encoded here directly from the field numbers
//! of `onnx.proto`; only the fields the model uses are written.

use std::path::Path;

use crate::policy::Policy;
use crate::{Activation, Error, Result};

/// ONNX IR version of the exported model (IR 7 goes with opset 13).
pub const IR_VERSION: u64 = 7;
/// Default-domain operator set of the exported model (`Clip` takes its bounds as inputs).
pub const OPSET: u64 = 13;

/// Who made an exported model, and extra `metadata_props` entries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OnnxModelInfo {
    /// `ModelProto.producer_name`.
    pub producer_name: String,
    /// `ModelProto.producer_version`.
    pub producer_version: String,
    /// Extra metadata entries, after the ones every export records (`obs_dim`, `act_dim`,
    /// `hidden_sizes`, `activation`, `normalized`); use other keys.
    pub metadata: Vec<(String, String)>,
}

impl Default for OnnxModelInfo {
    fn default() -> Self {
        Self {
            producer_name: "sac".into(),
            producer_version: env!("CARGO_PKG_VERSION").into(),
            metadata: Vec::new(),
        }
    }
}

/// `TensorProto.DataType.FLOAT`.
const FLOAT: u64 = 1;
/// `TensorProto.DataType.INT64`.
const INT64: u64 = 7;

/// A protobuf message being written (fields in the order they are added).
#[derive(Default)]
struct Message(Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.0.push((v as u8 & 0x7f) | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
    }

    fn key(&mut self, field: u32, wire_type: u8) {
        self.varint((u64::from(field) << 3) | u64::from(wire_type));
    }

    /// A varint field (`int64`, `int32`, enum).
    fn uint(&mut self, field: u32, v: u64) -> &mut Self {
        self.key(field, 0);
        self.varint(v);
        self
    }

    /// A length-delimited field (`bytes`, `string`, embedded message).
    fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, 2);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }

    fn string(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }

    fn message(&mut self, field: u32, m: &Message) -> &mut Self {
        self.bytes(field, &m.0)
    }
}

/// `TensorProto` with `dims`, `data_type`, `name` and little-endian `raw_data`.
fn tensor(name: &str, data_type: u64, dims: &[usize], raw: &[u8]) -> Message {
    let mut t = Message::default();
    for &d in dims {
        t.uint(1, d as u64);
    }
    t.uint(2, data_type).string(8, name).bytes(9, raw);
    t
}

fn f32_tensor(name: &str, dims: &[usize], values: impl IntoIterator<Item = f32>) -> Message {
    let raw: Vec<u8> = values.into_iter().flat_map(f32::to_le_bytes).collect();
    tensor(name, FLOAT, dims, &raw)
}

fn i64_tensor(name: &str, values: &[i64]) -> Message {
    let raw: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    tensor(name, INT64, &[values.len()], &raw)
}

/// `NodeProto` in the default domain.
fn node(op_type: &str, inputs: &[&str], output: &str) -> Message {
    let mut n = Message::default();
    for i in inputs {
        n.string(1, i);
    }
    n.string(2, output).string(3, output).string(4, op_type);
    n
}

/// `ValueInfoProto` of a `float32` matrix `[N, cols]` with a symbolic batch dimension `N`.
fn batch_matrix(name: &str, cols: usize) -> Message {
    let mut batch = Message::default();
    batch.string(2, "N");
    let mut width = Message::default();
    width.uint(1, cols as u64);
    let mut shape = Message::default();
    shape.message(1, &batch).message(1, &width);
    let mut tensor_type = Message::default();
    tensor_type.uint(1, FLOAT).message(2, &shape);
    let mut ty = Message::default();
    ty.message(1, &tensor_type);
    let mut v = Message::default();
    v.string(1, name).message(2, &ty);
    v
}

impl Policy {
    /// The policy as ONNX model bytes (graph in the [`crate::onnx`] module docs): `action =
    /// tanh(mean(normalize(obs)))`, the same function as [`Policy::act`] up to `f32` rounding.
    pub fn to_onnx(&self, info: &OnnxModelInfo) -> Vec<u8> {
        let sizes = self.actor().sizes();
        let params = self.actor().params();
        let mut nodes: Vec<Message> = Vec::new();
        let mut inits: Vec<Message> = Vec::new();
        let mut x = "obs".to_string();
        if let Some(n) = self.normalizer() {
            let (mean, inv) = n.scale();
            let d = self.obs_dim();
            inits.push(f32_tensor(
                "norm_mean",
                &[d],
                mean.iter().map(|&v| v as f32),
            ));
            inits.push(f32_tensor(
                "norm_inv_std",
                &[d],
                inv.iter().map(|&v| v as f32),
            ));
            inits.push(f32_tensor("norm_min", &[], [-n.clip as f32]));
            inits.push(f32_tensor("norm_max", &[], [n.clip as f32]));
            nodes.push(node("Sub", &["obs", "norm_mean"], "obs_centered"));
            nodes.push(node("Mul", &["obs_centered", "norm_inv_std"], "obs_scaled"));
            nodes.push(node(
                "Clip",
                &["obs_scaled", "norm_min", "norm_max"],
                "obs_normalized",
            ));
            x = "obs_normalized".into();
        }
        let n_layers = sizes.len() - 1;
        let mut off = 0;
        for l in 0..n_layers {
            let (n_in, n_out) = (sizes[l], sizes[l + 1]);
            let w = &params[off..off + n_in * n_out];
            let b = &params[off + n_in * n_out..off + n_in * n_out + n_out];
            off += n_in * n_out + n_out;
            // Column-major `W[i, j]` at `i + j n_in` -> row-major `[n_in, n_out]`.
            let row_major = (0..n_in).flat_map(|i| (0..n_out).map(move |j| w[i + j * n_in]));
            let (wn, bn) = (format!("layer{l}_weight"), format!("layer{l}_bias"));
            inits.push(f32_tensor(&wn, &[n_in, n_out], row_major));
            inits.push(f32_tensor(&bn, &[n_out], b.iter().copied()));
            let (mm, z) = (format!("layer{l}_matmul"), format!("layer{l}_linear"));
            nodes.push(node("MatMul", &[&x, &wn], &mm));
            nodes.push(node("Add", &[&mm, &bn], &z));
            x = z;
            if l + 1 < n_layers {
                let op = match self.actor().activation() {
                    Activation::Tanh => "Tanh",
                    Activation::Relu => "Relu",
                };
                let h = format!("layer{l}_{}", op.to_lowercase());
                nodes.push(node(op, &[&x], &h));
                x = h;
            }
        }
        let act_dim = self.act_dim() as i64;
        inits.push(i64_tensor("head_starts", &[0]));
        inits.push(i64_tensor("head_ends", &[act_dim]));
        inits.push(i64_tensor("head_axes", &[1]));
        nodes.push(node(
            "Slice",
            &[&x, "head_starts", "head_ends", "head_axes"],
            "mean",
        ));
        nodes.push(node("Tanh", &["mean"], "action"));

        let mut graph = Message::default();
        for n in &nodes {
            graph.message(1, n);
        }
        graph.string(2, "policy");
        for t in &inits {
            graph.message(5, t);
        }
        graph
            .message(11, &batch_matrix("obs", self.obs_dim()))
            .message(12, &batch_matrix("action", self.act_dim()));

        let hidden: Vec<String> = sizes[1..n_layers].iter().map(usize::to_string).collect();
        let activation = match self.actor().activation() {
            Activation::Tanh => "tanh",
            Activation::Relu => "relu",
        };
        let mut props: Vec<(String, String)> = vec![
            ("obs_dim".into(), self.obs_dim().to_string()),
            ("act_dim".into(), self.act_dim().to_string()),
            ("hidden_sizes".into(), hidden.join(",")),
            ("activation".into(), activation.into()),
            ("normalized".into(), self.normalizer().is_some().to_string()),
        ];
        props.extend(info.metadata.iter().cloned());

        let mut opset = Message::default();
        opset.string(1, "").uint(2, OPSET);
        let mut model = Message::default();
        model
            .uint(1, IR_VERSION)
            .string(2, &info.producer_name)
            .string(3, &info.producer_version)
            .message(7, &graph)
            .message(8, &opset);
        for (k, v) in &props {
            let mut e = Message::default();
            e.string(1, k).string(2, v);
            model.message(14, &e);
        }
        model.0
    }

    /// Writes [`Policy::to_onnx`] to `path` atomically (`atomic_file::write_atomic`).
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn write_onnx(&self, path: &Path, info: &OnnxModelInfo) -> Result<()> {
        atomic_file::write_atomic(path, &self.to_onnx(info)).map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    //! A small protobuf decoder and an interpreter of the exported graph's operators check the
    //! bytes: field numbers and wire types, the node list, and the actions against
    //! [`Policy::act`].

    use std::collections::HashMap;

    use super::*;
    use crate::{Mlp, ObsNormalizer, Rng};

    /// One decoded field: a varint or a length-delimited payload.
    #[derive(Clone, Debug)]
    enum Field<'a> {
        Varint(u64),
        Bytes(&'a [u8]),
    }

    fn read_varint(b: &[u8], pos: &mut usize) -> u64 {
        let mut v = 0u64;
        let mut shift = 0;
        loop {
            let byte = b[*pos];
            *pos += 1;
            v |= u64::from(byte & 0x7f) << shift;
            if byte < 0x80 {
                return v;
            }
            shift += 7;
        }
    }

    /// Decodes one message into `(field number, value)` pairs; panics on wire types the encoder
    /// never writes, or on trailing garbage.
    fn decode(b: &[u8]) -> Vec<(u32, Field<'_>)> {
        let mut pos = 0;
        let mut out = Vec::new();
        while pos < b.len() {
            let key = read_varint(b, &mut pos);
            let (field, wire) = ((key >> 3) as u32, key & 7);
            match wire {
                0 => out.push((field, Field::Varint(read_varint(b, &mut pos)))),
                2 => {
                    let n = read_varint(b, &mut pos) as usize;
                    out.push((field, Field::Bytes(&b[pos..pos + n])));
                    pos += n;
                }
                w => panic!("unexpected wire type {w} for field {field}"),
            }
        }
        assert_eq!(pos, b.len());
        out
    }

    fn all<'a>(m: &[(u32, Field<'a>)], field: u32) -> Vec<Field<'a>> {
        m.iter()
            .filter(|(f, _)| *f == field)
            .map(|(_, v)| v.clone())
            .collect()
    }

    fn bytes<'a>(m: &[(u32, Field<'a>)], field: u32) -> Vec<&'a [u8]> {
        all(m, field)
            .into_iter()
            .map(|v| match v {
                Field::Bytes(b) => b,
                Field::Varint(_) => panic!("field {field} is a varint"),
            })
            .collect()
    }

    fn strings(m: &[(u32, Field<'_>)], field: u32) -> Vec<String> {
        bytes(m, field)
            .into_iter()
            .map(|b| String::from_utf8(b.to_vec()).unwrap())
            .collect()
    }

    fn varints(m: &[(u32, Field<'_>)], field: u32) -> Vec<u64> {
        all(m, field)
            .into_iter()
            .map(|v| match v {
                Field::Varint(x) => x,
                Field::Bytes(_) => panic!("field {field} is length-delimited"),
            })
            .collect()
    }

    struct Node {
        op: String,
        inputs: Vec<String>,
        output: String,
    }

    /// A tensor: dims and values (`f32` widened, or `i64` as `f64`).
    #[derive(Clone, Debug)]
    struct Tensor {
        dims: Vec<usize>,
        data: Vec<f64>,
    }

    struct Model {
        ir_version: u64,
        opset: (String, u64),
        producer: String,
        metadata: Vec<(String, String)>,
        nodes: Vec<Node>,
        inits: HashMap<String, Tensor>,
        input: (String, Vec<String>),
        output: (String, Vec<String>),
    }

    /// `ValueInfoProto` -> (name, dims as `dim_value` or `dim_param` strings); checks `FLOAT`.
    fn value_info(b: &[u8]) -> (String, Vec<String>) {
        let v = decode(b);
        let ty = decode(bytes(&v, 2)[0]);
        let tensor_type = decode(bytes(&ty, 1)[0]);
        assert_eq!(varints(&tensor_type, 1), [FLOAT]);
        let shape = decode(bytes(&tensor_type, 2)[0]);
        let dims = bytes(&shape, 1)
            .into_iter()
            .map(|d| {
                let d = decode(d);
                match d.as_slice() {
                    [(1, Field::Varint(x))] => x.to_string(),
                    [(2, Field::Bytes(s))] => String::from_utf8(s.to_vec()).unwrap(),
                    other => panic!("bad dimension {other:?}"),
                }
            })
            .collect();
        (strings(&v, 1)[0].clone(), dims)
    }

    fn parse(model: &[u8]) -> Model {
        let m = decode(model);
        for (f, _) in &m {
            assert!([1, 2, 3, 7, 8, 14].contains(f), "ModelProto field {f}");
        }
        let opset = decode(bytes(&m, 8)[0]);
        let graph = decode(bytes(&m, 7)[0]);
        for (f, _) in &graph {
            assert!([1, 2, 5, 11, 12].contains(f), "GraphProto field {f}");
        }
        let nodes = bytes(&graph, 1)
            .into_iter()
            .map(|n| {
                let n = decode(n);
                for (f, _) in &n {
                    assert!([1, 2, 3, 4].contains(f), "NodeProto field {f}");
                }
                Node {
                    op: strings(&n, 4)[0].clone(),
                    inputs: strings(&n, 1),
                    output: strings(&n, 2)[0].clone(),
                }
            })
            .collect();
        let inits = bytes(&graph, 5)
            .into_iter()
            .map(|t| {
                let t = decode(t);
                for (f, _) in &t {
                    assert!([1, 2, 8, 9].contains(f), "TensorProto field {f}");
                }
                let dims: Vec<usize> = varints(&t, 1).iter().map(|&d| d as usize).collect();
                let raw = bytes(&t, 9)[0];
                let data: Vec<f64> = match varints(&t, 2)[..] {
                    [FLOAT] => raw
                        .chunks_exact(4)
                        .map(|c| f64::from(f32::from_le_bytes(c.try_into().unwrap())))
                        .collect(),
                    [INT64] => raw
                        .chunks_exact(8)
                        .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                        .collect(),
                    ref other => panic!("data type {other:?}"),
                };
                assert_eq!(
                    data.len(),
                    dims.iter().product::<usize>(),
                    "raw_data length"
                );
                (strings(&t, 8)[0].clone(), Tensor { dims, data })
            })
            .collect();
        let metadata = bytes(&m, 14)
            .into_iter()
            .map(|e| {
                let e = decode(e);
                (strings(&e, 1)[0].clone(), strings(&e, 2)[0].clone())
            })
            .collect();
        Model {
            ir_version: varints(&m, 1)[0],
            opset: (strings(&opset, 1)[0].clone(), varints(&opset, 2)[0]),
            producer: strings(&m, 2)[0].clone(),
            metadata,
            nodes,
            inits,
            input: value_info(bytes(&graph, 11)[0]),
            output: value_info(bytes(&graph, 12)[0]),
        }
    }

    /// Broadcasts `b` (same shape, a row `[cols]` or a scalar) over the matrix `a`.
    fn elementwise(a: &Tensor, b: &Tensor, f: impl Fn(f32, f32) -> f32) -> Tensor {
        let cols = a.dims[1];
        let data = a
            .data
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let y = match b.data.len() {
                    1 => b.data[0],
                    n if n == cols => b.data[k % cols],
                    _ => b.data[k],
                };
                f64::from(f(x as f32, y as f32))
            })
            .collect();
        Tensor {
            dims: a.dims.clone(),
            data,
        }
    }

    /// Runs the graph in `f32` on a `[rows, cols]` row-major input.
    fn run(m: &Model, obs: Tensor) -> Tensor {
        let mut values = m.inits.clone();
        values.insert("obs".into(), obs);
        for n in &m.nodes {
            let arg = |k: usize| &values[&n.inputs[k]];
            let map = |f: fn(f32) -> f32| {
                let a = arg(0);
                Tensor {
                    dims: a.dims.clone(),
                    data: a.data.iter().map(|&x| f64::from(f(x as f32))).collect(),
                }
            };
            let out = match n.op.as_str() {
                "Sub" => elementwise(arg(0), arg(1), |x, y| x - y),
                "Mul" => elementwise(arg(0), arg(1), |x, y| x * y),
                "Add" => elementwise(arg(0), arg(1), |x, y| x + y),
                "Clip" => {
                    let (lo, hi) = (arg(1).data[0] as f32, arg(2).data[0] as f32);
                    map_clip(arg(0), lo, hi)
                }
                "Tanh" => map(f32::tanh),
                "Relu" => map(|x| x.max(0.0)),
                "MatMul" => {
                    let (a, w) = (arg(0), arg(1));
                    let (rows, k, cols) = (a.dims[0], a.dims[1], w.dims[1]);
                    assert_eq!(w.dims[0], k);
                    let mut data = vec![0.0; rows * cols];
                    for r in 0..rows {
                        for c in 0..cols {
                            let mut s = 0.0f32;
                            for i in 0..k {
                                s += a.data[r * k + i] as f32 * w.data[i * cols + c] as f32;
                            }
                            data[r * cols + c] = f64::from(s);
                        }
                    }
                    Tensor {
                        dims: vec![rows, cols],
                        data,
                    }
                }
                "Slice" => {
                    let a = arg(0);
                    assert_eq!(arg(3).data, [1.0], "slice axis");
                    let (start, end) = (arg(1).data[0] as usize, arg(2).data[0] as usize);
                    let (rows, cols) = (a.dims[0], a.dims[1]);
                    let data = (0..rows)
                        .flat_map(|r| a.data[r * cols + start..r * cols + end].to_vec())
                        .collect();
                    Tensor {
                        dims: vec![rows, end - start],
                        data,
                    }
                }
                op => panic!("operator {op} not expected"),
            };
            values.insert(n.output.clone(), out);
        }
        values.remove("action").unwrap()
    }

    fn map_clip(a: &Tensor, lo: f32, hi: f32) -> Tensor {
        Tensor {
            dims: a.dims.clone(),
            data: a
                .data
                .iter()
                .map(|&x| f64::from((x as f32).clamp(lo, hi)))
                .collect(),
        }
    }

    fn policy(sizes: &[usize], activation: Activation, normalized: bool, seed: u64) -> Policy {
        let mut rng = Rng::new(seed);
        let actor = Mlp::<f32>::new(sizes, activation, &mut rng);
        let obs_dim = sizes[0];
        let normalizer = normalized.then(|| {
            let mut n = ObsNormalizer::new(obs_dim, 3.0);
            let mut o = vec![0.0f64; obs_dim];
            for _ in 0..50 {
                rng.fill_normal(&mut o);
                for (j, x) in o.iter_mut().enumerate() {
                    *x = 2.0 * j as f64 - 1.0 + (1.0 + j as f64) * *x;
                }
                n.update(&o);
            }
            n
        });
        Policy::from_parts(actor, sizes[sizes.len() - 1] / 2, normalizer).unwrap()
    }

    fn check_actions(p: &Policy, seed: u64) -> f64 {
        let m = parse(&p.to_onnx(&OnnxModelInfo::default()));
        let (rows, d) = (7, p.obs_dim());
        let mut rng = Rng::new(seed);
        // Spread wide enough that the normalizer's clip is reached for some components.
        let mut obs = vec![0.0f64; rows * d];
        rng.fill_normal(&mut obs);
        for (k, x) in obs.iter_mut().enumerate() {
            *x = f64::from((4.0 * *x * (1.0 + (k % d) as f64)) as f32);
        }
        let got = run(
            &m,
            Tensor {
                dims: vec![rows, d],
                data: obs.clone(),
            },
        );
        assert_eq!(got.dims, [rows, p.act_dim()]);
        let mut worst = 0.0f64;
        for r in 0..rows {
            let want = p.act(&obs[r * d..(r + 1) * d]).unwrap();
            for (j, w) in want.iter().enumerate() {
                worst = worst.max((got.data[r * p.act_dim() + j] - w).abs());
            }
        }
        worst
    }

    fn ops(m: &Model) -> Vec<&str> {
        m.nodes.iter().map(|n| n.op.as_str()).collect()
    }

    #[test]
    fn model_fields_and_metadata() {
        let p = policy(&[5, 8, 8, 6], Activation::Tanh, true, 1);
        let info = OnnxModelInfo {
            producer_name: "jumpctl".into(),
            producer_version: "9.9".into(),
            metadata: vec![("source".into(), "x.sacp".into())],
        };
        let m = parse(&p.to_onnx(&info));
        assert_eq!(m.ir_version, IR_VERSION);
        assert_eq!(m.opset, (String::new(), OPSET));
        assert_eq!(m.producer, "jumpctl");
        let meta: HashMap<_, _> = m.metadata.iter().cloned().collect();
        assert_eq!(meta["obs_dim"], "5");
        assert_eq!(meta["act_dim"], "3");
        assert_eq!(meta["hidden_sizes"], "8,8");
        assert_eq!(meta["activation"], "tanh");
        assert_eq!(meta["normalized"], "true");
        assert_eq!(meta["source"], "x.sacp");
        assert_eq!(m.input, ("obs".into(), vec!["N".into(), "5".into()]));
        assert_eq!(m.output, ("action".into(), vec!["N".into(), "3".into()]));
        assert_eq!(m.inits["layer0_weight"].dims, [5, 8]);
        assert_eq!(m.inits["layer2_weight"].dims, [8, 6]);
        assert_eq!(m.inits["layer2_bias"].dims, [6]);
        assert_eq!(m.inits["norm_min"].dims, Vec::<usize>::new());
        assert_eq!(m.inits["norm_max"].data, [3.0]);
        // Row-major weights: element (i, j) of layer 0 is the column-major parameter i + 5 j.
        let w = &m.inits["layer0_weight"].data;
        assert_eq!(w[2 * 8 + 7], f64::from(p.actor().params()[2 + 7 * 5]));
    }

    #[test]
    fn node_list_with_and_without_normalizer() {
        let with = parse(
            &policy(&[780, 256, 256, 24], Activation::Tanh, true, 2)
                .to_onnx(&OnnxModelInfo::default()),
        );
        assert_eq!(
            ops(&with),
            [
                "Sub", "Mul", "Clip", "MatMul", "Add", "Tanh", "MatMul", "Add", "Tanh", "MatMul",
                "Add", "Slice", "Tanh"
            ]
        );
        let without = parse(
            &policy(&[4, 16, 2], Activation::Relu, false, 3).to_onnx(&OnnxModelInfo::default()),
        );
        assert_eq!(
            ops(&without),
            ["MatMul", "Add", "Relu", "MatMul", "Add", "Slice", "Tanh"]
        );
        assert_eq!(without.nodes[0].inputs[0], "obs");
        assert!(!without.inits.contains_key("norm_mean"));
        assert_eq!(without.inits["head_ends"].data, [1.0]);
    }

    #[test]
    fn graph_computes_the_policy_actions() {
        for (sizes, activation, normalized) in [
            (&[6, 32, 32, 8][..], Activation::Tanh, true),
            (&[6, 32, 32, 8][..], Activation::Tanh, false),
            (&[5, 16, 4][..], Activation::Relu, true),
            (&[5, 64, 64, 64, 2][..], Activation::Relu, false),
        ] {
            let p = policy(sizes, activation, normalized, 4);
            let worst = check_actions(&p, 5);
            assert!(
                worst < 1e-5,
                "{sizes:?} {activation:?} normalized={normalized}: max |diff| {worst}"
            );
        }
    }

    #[test]
    fn writes_the_file_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.onnx");
        let p = policy(&[3, 4, 2], Activation::Tanh, false, 6);
        p.write_onnx(&path, &OnnxModelInfo::default()).unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            p.to_onnx(&OnnxModelInfo::default())
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
