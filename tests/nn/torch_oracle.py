#!/usr/bin/python3
"""PyTorch oracle for the nn cross-check test (DESIGN.md §4: the hand-written backward passes
are checked against PyTorch). Run with Debian's python3-torch:

    /usr/bin/python3 torch_oracle.py IN.safetensors OUT.safetensors

IN holds the initial parameters ("param.<name>", PyTorch layout), the batch and, in its
metadata, the case ("dqn", "sert" or "qmix"), the prefix of the parameter names, the learning
rates and the number of Adam steps. OUT receives "loss" [steps] (the loss before each step),
"grad.<name>" (gradients at the initial parameters, agent values included as "grad.qs") and
"final.<name>" (the parameters after the steps). The safetensors reader and writer are here
because the `safetensors` package is not installed.
"""
import json
import struct
import sys

DTYPES = {"F32": ("f", 4), "I32": ("i", 4), "I64": ("q", 8)}


def read_safetensors(path):
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8 : 8 + n])
    meta = header.pop("__metadata__", {})
    data = raw[8 + n :]
    tensors = {}
    for name, info in header.items():
        code, size = DTYPES[info["dtype"]]
        begin, end = info["data_offsets"]
        count = (end - begin) // size
        values = struct.unpack("<%d%s" % (count, code), data[begin:end])
        dtype = torch.float32 if info["dtype"] == "F32" else torch.int64
        tensors[name] = torch.tensor(values, dtype=dtype).reshape(info["shape"])
    return tensors, meta


def write_safetensors(path, tensors):
    header, blobs, offset = {}, [], 0
    for name, t in tensors.items():
        t = t.detach().to(torch.float32).contiguous()
        blob = struct.pack("<%df" % t.numel(), *t.flatten().tolist())
        header[name] = {"dtype": "F32", "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(blob)]}
        blobs.append(blob)
        offset += len(blob)
    text = json.dumps(header).encode()
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + b"".join(blobs))


def linear(params, name, x):
    return F.linear(x, params[name + ".weight"], params[name + ".bias"])


def dqn_loss(params, batch, prefix):
    # Primary Q-network (paper Table 1): in -> 128 -> 64 -> 4, ReLU, linear output; MSE on the
    # taken actions against a fixed target.
    h = F.relu(linear(params, prefix + ".0", batch["x"]))
    h = F.relu(linear(params, prefix + ".1", h))
    q = linear(params, prefix + ".2", h)
    taken = q.gather(1, batch["actions"].long().unsqueeze(1)).squeeze(1)
    return F.mse_loss(taken, batch["target"])


def sert_loss(params, batch, prefix):
    # SERT hypernetwork S -> 256 -> 256 -> N with ReLU on every layer; Q_tot = sum_i w_i q_i.
    h = F.relu(linear(params, prefix + ".hyper.0", batch["state"]))
    h = F.relu(linear(params, prefix + ".hyper.1", h))
    w = F.relu(linear(params, prefix + ".hyper.2", h))
    qtot = (w * batch["qs"]).sum(dim=1)
    return F.mse_loss(qtot, batch["target"])


def sert_per_agent_loss(params, batch, prefix, head, width):
    # One hypernetwork (head, slot_i, tail) -> 256 -> 256 -> 1 per UAV over a state laid out
    # as [head | N slots of width | tail]; Q_tot = sum_i w_i q_i.
    states, qs = batch["state"], batch["qs"]
    b, n = qs.shape
    slots = states[:, head:head + n * width].reshape(b, n, width)
    shared = lambda part: part.unsqueeze(1).expand(b, n, part.shape[1])
    x = torch.cat([shared(states[:, :head]), slots, shared(states[:, head + n * width:])], dim=2)
    h = F.relu(linear(params, prefix + ".hyper.0", x))
    h = F.relu(linear(params, prefix + ".hyper.1", h))
    w = F.relu(linear(params, prefix + ".hyper.2", h)).squeeze(2)
    qtot = (w * qs).sum(dim=1)
    return F.mse_loss(qtot, batch["target"])


def qmix_loss(params, batch, prefix, embed):
    # PyMARL's QMixer with hypernet_layers = 1.
    states, qs = batch["state"], batch["qs"]
    n = qs.shape[1]
    w1 = torch.abs(linear(params, prefix + ".hyper_w_1", states)).view(-1, n, embed)
    b1 = linear(params, prefix + ".hyper_b_1", states).view(-1, 1, embed)
    hidden = F.elu(torch.bmm(qs.view(-1, 1, n), w1) + b1)
    w_final = torch.abs(linear(params, prefix + ".hyper_w_final", states)).view(-1, embed, 1)
    v = linear(params, prefix + ".V.2", F.relu(linear(params, prefix + ".V.0", states)))
    qtot = (torch.bmm(hidden, w_final) + v.view(-1, 1, 1)).view(-1)
    return F.mse_loss(qtot, batch["target"])


def main():
    tensors, meta = read_safetensors(sys.argv[1])
    case, prefix, steps = meta["case"], meta["prefix"], int(meta["steps"])
    params = {k[len("param."):]: v.clone().requires_grad_(True)
              for k, v in tensors.items() if k.startswith("param.")}
    batch = {k: v for k, v in tensors.items() if not k.startswith("param.")}
    if "qs" in batch:
        batch["qs"].requires_grad_(True)

    if case == "dqn":
        loss_fn = lambda: dqn_loss(params, batch, prefix)
        groups = [{"params": list(params.values()), "lr": float(meta["lr"])}]
    elif case in ("sert", "sert_per_agent"):
        if case == "sert":
            loss_fn = lambda: sert_loss(params, batch, prefix)
        else:
            head, width = int(meta["head"]), int(meta["width"])
            loss_fn = lambda: sert_per_agent_loss(params, batch, prefix, head, width)
        hidden = [params[prefix + ".hyper.%d.%s" % (k, p)] for k in (0, 1) for p in ("weight", "bias")]
        output = [params[prefix + ".hyper.2." + p] for p in ("weight", "bias")]
        groups = [{"params": hidden, "lr": float(meta["lr_hidden"])},
                  {"params": output, "lr": float(meta["lr_output"])}]
    elif case == "qmix":
        embed = int(meta["embed"])
        loss_fn = lambda: qmix_loss(params, batch, prefix, embed)
        groups = [{"params": list(params.values()), "lr": float(meta["lr"])}]
    else:
        raise SystemExit("unknown case " + case)

    optimizer = torch.optim.Adam(groups)  # defaults: betas (0.9, 0.999), eps 1e-8
    out, losses = {}, []
    for step in range(steps):
        optimizer.zero_grad()
        if "qs" in batch and batch["qs"].grad is not None:
            batch["qs"].grad = None
        loss = loss_fn()
        loss.backward()
        losses.append(loss.item())
        if step == 0:
            for name, p in params.items():
                out["grad." + name] = p.grad.clone()
            if "qs" in batch:
                out["grad.qs"] = batch["qs"].grad.clone()
        optimizer.step()
    out["loss"] = torch.tensor(losses, dtype=torch.float32)
    for name, p in params.items():
        out["final." + name] = p
    write_safetensors(sys.argv[2], out)


if __name__ == "__main__":
    try:
        import torch
        import torch.nn.functional as F
    except ImportError as e:
        sys.stderr.write("torch_oracle: PyTorch is missing (%s); install python3-torch\n" % e)
        sys.exit(3)
    torch.set_num_threads(1)
    torch.set_default_dtype(torch.float32)
    main()
