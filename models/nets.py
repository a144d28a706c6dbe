"""The networks: a text-only seq2seq (Text LSTM, and the neuro-symbolic parser) and MAM.

Both expose ``start(batch) -> state`` and ``step(state, prev) -> (logits, state)``
so teacher forcing, greedy decoding and REINFORCE sampling share one loop
(``models.decode``). Attention is the paper's equation 1 (Luong's "general"
score): a_t = softmax(h_t^T W_a h_s), c_t = sum_s a_t(s) h_s,
h~_t = tanh(W_c [c_t; h_t]).
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn.utils.rnn import pack_padded_sequence, pad_packed_sequence

NEG = -1e9


class BiEncoder(nn.Module):
    """A bidirectional LSTM over embedded inputs; outputs, final state (h, c), mask."""

    def __init__(self, d_in: int, hidden: int):
        super().__init__()
        self.rnn = nn.LSTM(d_in, hidden, batch_first=True, bidirectional=True)

    def forward(self, x: torch.Tensor, lengths: torch.Tensor):
        packed = pack_padded_sequence(x, lengths.clamp(min=1).cpu(), batch_first=True, enforce_sorted=False)
        out, (h, c) = self.rnn(packed)
        out, _ = pad_packed_sequence(out, batch_first=True, total_length=x.shape[1])
        mask = torch.arange(x.shape[1])[None, :] < lengths[:, None]
        return out, (torch.cat([h[0], h[1]], -1), torch.cat([c[0], c[1]], -1)), mask


class Attention(nn.Module):
    """Paper eq. 1: general score, masked softmax, context, tanh(W_c [c; h])."""

    def __init__(self, d_query: int, d_mem: int, d_out: int):
        super().__init__()
        self.w_a = nn.Linear(d_query, d_mem, bias=False)
        self.w_c = nn.Linear(d_mem + d_query, d_out)

    def forward(self, h: torch.Tensor, mem: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        score = torch.bmm(mem, self.w_a(h).unsqueeze(2)).squeeze(2).masked_fill(~mask, NEG)
        ctx = torch.bmm(torch.softmax(score, -1).unsqueeze(1), mem).squeeze(1)
        return torch.tanh(self.w_c(torch.cat([ctx, h], -1)))


class TextSeq2Seq(nn.Module):
    """Instruction words -> output tokens; never sees the scene (the blind Text LSTM)."""

    def __init__(self, n_words: int, n_out: int, emb: int = 64, hidden: int = 128):
        super().__init__()
        self.embed = nn.Embedding(n_words, emb, padding_idx=0)
        self.enc = BiEncoder(emb, hidden)
        self.out_embed = nn.Embedding(n_out, emb, padding_idx=0)
        self.cell = nn.LSTMCell(emb, 2 * hidden)
        self.att = Attention(2 * hidden, 2 * hidden, 2 * hidden)
        self.proj = nn.Linear(2 * hidden, n_out)

    def start(self, batch):
        mem, (h, c), mask = self.enc(self.embed(batch.text), batch.text_len)
        return {"mem": mem, "mask": mask, "h": h, "c": c}

    def step(self, st: dict, prev: torch.Tensor):
        h, c = self.cell(self.out_embed(prev), (st["h"], st["c"]))
        logits = self.proj(self.att(h, st["mem"], st["mask"]))
        return logits, dict(st, h=h, c=c)


class MAM(nn.Module):
    """The Multimodal Attention Model (paper section 4) with a pointer over scene objects.

    Scene BiLSTM over per-object attribute vectors and text BiLSTM over words;
    their final states, concatenated, start a unidirectional LSTM decoder;
    attention over each encoder's outputs gives two context-aware outputs,
    each projected, concatenated, then projected onto the fixed tokens. The
    ``move::<i>`` / ``avoid::<i>`` slots are scored by a pointer: a per-kind
    bias from the same projection plus v_k^T tanh(W_q q + W_o o_i) against
    scene object i's encoder output o_i (slots past the scene's objects are
    masked). An object token fed back to the decoder adds W_in o_i to its
    embedding, so the decoder knows which object it named.
    """

    def __init__(self, n_words: int, space, d_obj: int, emb: int = 64, hidden: int = 128, proj: int = 128):
        super().__init__()
        self.space = space
        self.embed = nn.Embedding(n_words, emb, padding_idx=0)
        self.obj_in = nn.Sequential(nn.Linear(d_obj, emb), nn.ReLU())
        self.text_enc = BiEncoder(emb, hidden)
        self.scene_enc = BiEncoder(emb, hidden)
        dec, mem = 4 * hidden, 2 * hidden
        self.out_embed = nn.Embedding(len(space), emb, padding_idx=0)
        self.obj_feed = nn.Linear(mem, emb)
        self.cell = nn.LSTMCell(emb, dec)
        self.att_scene = Attention(dec, mem, dec)
        self.att_text = Attention(dec, mem, dec)
        self.p_scene = nn.Linear(dec, proj)
        self.p_text = nn.Linear(dec, proj)
        self.fixed = nn.Linear(2 * proj, space.n_fixed + 2)  # fixed tokens + move / avoid biases
        self.ptr_q = nn.Linear(2 * proj, proj)
        self.ptr_o = nn.Linear(mem, proj, bias=False)
        self.ptr_v = nn.Linear(proj, 2, bias=False)  # one score per kind (move, avoid)

    def start(self, batch):
        tmem, (th, tc), tmask = self.text_enc(self.embed(batch.text), batch.text_len)
        smem, (sh, sc), smask = self.scene_enc(self.obj_in(batch.scene), batch.n_obj)
        return {"tmem": tmem, "tmask": tmask, "smem": smem, "smask": smask,
                "h": torch.cat([sh, th], -1), "c": torch.cat([sc, tc], -1)}

    def _feed(self, st: dict, prev: torch.Tensor) -> torch.Tensor:
        x = self.out_embed(prev)
        obj = prev - self.space.n_fixed
        is_obj = obj >= 0
        if bool(is_obj.any()):
            j = (obj % self.space.max_objects).clamp(max=st["smem"].shape[1] - 1)
            o = st["smem"][torch.arange(prev.shape[0]), j]
            x = x + self.obj_feed(o) * is_obj.unsqueeze(1)
        return x

    def step(self, st: dict, prev: torch.Tensor):
        h, c = self.cell(self._feed(st, prev), (st["h"], st["c"]))
        q = torch.cat([self.p_scene(self.att_scene(h, st["smem"], st["smask"])),
                       self.p_text(self.att_text(h, st["tmem"], st["tmask"]))], -1)
        base = self.fixed(q)
        fixed, kinds = base[:, :-2], base[:, -2:]
        ptr = self.ptr_v(torch.tanh(self.ptr_q(q).unsqueeze(1) + self.ptr_o(st["smem"])))  # B x N x 2
        ptr = ptr + kinds.unsqueeze(1)
        ptr = ptr.masked_fill(~st["smask"].unsqueeze(2), NEG)
        m = self.space.max_objects
        full = ptr.new_full((ptr.shape[0], m, 2), NEG)
        full[:, :ptr.shape[1]] = ptr[:, :m]
        logits = torch.cat([fixed, full[:, :, 0], full[:, :, 1]], -1)
        return logits, dict(st, h=h, c=c)
