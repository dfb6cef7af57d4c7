"""The PIGINet model (the paper's section 4, Figure 2).

Each token is the average of its elements' embeddings (its word, its objects, its values) plus a
positional encoding: sinusoidal by index for actions, one learned vector shared by all goal tokens and
another shared by all initial tokens. A Transformer encoder reads plan, goal, init in that order with
full attention, except that an action cannot attend to later actions; the first position's output
through Linear and Sigmoid is the probability that the skeleton can be refined (`readout: last_action`
reads the last action's output instead, which the mask lets see the whole plan). A second Linear on the
same output (`cost_head`) predicts the log of the binder samples refining the skeleton draws, bound or not:
the planner orders by probability over expected cost (`planning.scorers.select`).
"""

import torch
from torch import nn

from pigi_sapien.learning.batch import PAD_PART, Batch
from pigi_sapien.learning.phrases import VOCABULARY
from pigi_sapien.learning.settings import ModelSettings
from pigi_sapien.learning.tokens import GOAL, INIT, PLAN, VALUE_KINDS
from pigi_sapien.learning.values import VECTOR_SIZE


def sinusoid(positions: torch.Tensor, width: int) -> torch.Tensor:
    """The Transformer's sinusoidal encoding of integer positions: (...,) -> (..., width)."""
    half = torch.arange(0, width, 2, dtype=torch.float32)
    angles = positions.unsqueeze(-1).float() / torch.pow(10000.0, half / width)
    out = torch.zeros(*positions.shape, width)
    out[..., 0::2] = torch.sin(angles)
    out[..., 1::2] = torch.cos(angles)[..., : width // 2]
    return out


def attention_block(part: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
    """(B, T, T) bool, True where query i may NOT attend to key j: an action to a later action."""
    plan = part == PLAN
    later = position.unsqueeze(1) > position.unsqueeze(2)  # [b, i, j]: position j > position i
    return plan.unsqueeze(2) & plan.unsqueeze(1) & later


class PIGINet(nn.Module):
    text_features: torch.Tensor  # a buffer: (vocabulary, size) phrase features, or the identity (one-hot)

    def __init__(self, settings: ModelSettings, image_size: int, text_features: torch.Tensor | None):
        """`image_size`: the pretrained image features' size; `text_features`: (vocabulary, size) features of
        the phrases of `phrases.VOCABULARY` from the pretrained text encoder (None for `text: onehot`)."""
        super().__init__()
        self.settings = settings
        self.image_size = image_size
        width = settings.width
        self.image_mlp = nn.Sequential(
            nn.Linear(image_size, 2 * width), nn.ReLU(), nn.Linear(2 * width, width), nn.ReLU(), nn.Linear(width, width)
        )
        self.identity = nn.Embedding(settings.identities, width)
        self.parent = nn.Embedding(settings.identities + 1, width)  # the last row: no parent
        self.place = nn.Linear(4, width)
        self.value = nn.Sequential(nn.Linear(VECTOR_SIZE, width), nn.ReLU())
        self.free = nn.Embedding(len(VALUE_KINDS), width)
        if settings.text == "pretrained":
            if text_features is None or text_features.shape[0] != len(VOCABULARY):
                raise ValueError(f"text: pretrained needs ({len(VOCABULARY)}, size) phrase features")
            self.register_buffer("text_features", text_features.float().clone())
            self.text = nn.Sequential(nn.Linear(text_features.shape[1], width), nn.ReLU())
        else:
            self.register_buffer("text_features", torch.eye(len(VOCABULARY)))
            self.text = nn.Sequential(nn.Linear(len(VOCABULARY), width, bias=False))
        self.goal_position = nn.Parameter(torch.randn(width) * 0.02)
        self.init_position = nn.Parameter(torch.randn(width) * 0.02)
        layer = nn.TransformerEncoderLayer(
            width, settings.heads, settings.feedforward, settings.dropout, batch_first=True
        )
        self.encoder = nn.TransformerEncoder(layer, settings.layers, enable_nested_tensor=False)
        self.head = nn.Linear(width, 1)
        # What refining the skeleton costs: log binder samples, whatever the outcome (`ModelSettings.cost_head`).
        self.cost = nn.Linear(width, 1) if settings.cost_head else None
        # Embedding tables start small, like the learned positions: N(0, 1) rows would be ~sqrt(width) long
        # and drown the crop, value and word embeddings they are added to.
        for table in (self.identity, self.parent, self.free):
            nn.init.normal_(table.weight, std=0.02)

    def element_table(self, batch: Batch) -> torch.Tensor:
        """(objects + values + 1, width): every element's embedding and a zero row for padding."""
        width = self.settings.width
        objects = torch.zeros(batch.identities.shape[0], width)
        if self.settings.objects in ("image", "both") and len(batch.identities):
            objects = objects + self.image_mlp(batch.image_features)
            if self.settings.places:
                objects = objects + self.place(batch.windows)
        if self.settings.objects in ("name", "both") and len(batch.identities):
            objects = objects + self.identity(batch.identities)
            if self.settings.parents:
                objects = objects + self.parent(batch.parents)
        values = torch.zeros(batch.value_free.shape[0], width)
        if len(batch.value_free):
            known = self.value(batch.value_vectors)
            free = self.free(batch.value_free.clamp(min=0))
            values = torch.where((batch.value_free >= 0).unsqueeze(1), free, known)
        return torch.cat([objects, values, torch.zeros(1, width)])

    def embed(self, batch: Batch) -> torch.Tensor:
        """(B, T, width): averaged element embeddings plus positional encodings; zeros at padding."""
        table = self.element_table(batch)
        words = self.text(self.text_features[batch.words])
        tokens = (words + table[batch.elements].sum(dim=2)) / (1 + batch.counts).unsqueeze(-1)
        positional = torch.where(
            (batch.part == PLAN).unsqueeze(-1), sinusoid(batch.position, self.settings.width), torch.zeros(1)
        )
        positional = positional + (batch.part == GOAL).unsqueeze(-1) * self.goal_position
        positional = positional + (batch.part == INIT).unsqueeze(-1) * self.init_position
        return (tokens + positional) * (batch.part != PAD_PART).unsqueeze(-1)

    def forward(self, batch: Batch) -> torch.Tensor:
        """Logits (B,): feasibility before the sigmoid."""
        return self.head(self.readout(batch)).squeeze(-1)

    def outputs(self, batch: Batch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Logits (B,) and, with a cost head, the predicted log cost of refining each skeleton (B,)."""
        read = self.readout(batch)
        cost = self.cost(read).squeeze(-1) if self.cost is not None else None
        return self.head(read).squeeze(-1), cost

    def readout(self, batch: Batch) -> torch.Tensor:
        """(B, width): the encoder's output at the read position, which the heads read."""
        x = self.embed(batch)
        blocked = attention_block(batch.part, batch.position)
        padding = batch.part == PAD_PART
        if self.settings.readout == "first":
            read = torch.zeros(x.shape[0], dtype=torch.long)
        else:  # the last action token: plan tokens come first, so it sits at (plan length - 1)
            read = (batch.part == PLAN).sum(dim=1) - 1
        rows = torch.arange(x.shape[0])
        if self.training:
            x = self.encoder(
                x, mask=blocked.repeat_interleave(self.settings.heads, dim=0), src_key_padding_mask=padding
            )
            return x[rows, read]
        # Scoring reads one position, so the last layer runs for that query alone: its keys and values
        # for every token, its attention and feed-forward for one (a quarter of that layer's work).
        *first, last = self.encoder.layers
        per_head = blocked.repeat_interleave(self.settings.heads, dim=0)
        for layer in first:
            x = layer(x, src_mask=per_head, src_key_padding_mask=padding)
        return _read_layer(last, x, read, blocked[rows, read] | padding)

    @torch.no_grad()
    def probabilities(self, batch: Batch) -> torch.Tensor:
        return self.estimates(batch)[0]

    @torch.no_grad()
    def estimates(self, batch: Batch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Feasibility probabilities (B,) and, with a cost head, the expected refinement cost (B,): binder
        samples plus `train.COST_FLOOR` (the head predicts the log of that sum), so always positive."""
        was = self.training
        self.eval()
        try:
            logits, log_cost = self.outputs(batch)
            return torch.sigmoid(logits), None if log_cost is None else torch.exp(log_cost)
        finally:
            self.train(was)


def _read_layer(
    layer: nn.TransformerEncoderLayer, x: torch.Tensor, read: torch.Tensor, blocked: torch.Tensor
) -> torch.Tensor:
    """A post-norm ReLU encoder layer's output (B, width) at position `read` (B,) of x (B, T, width) only,
    keys masked where `blocked` (B, T) is true: the same numbers as the whole layer's output there."""
    attention = layer.self_attn
    batch, length, width = x.shape
    heads = attention.num_heads
    w_q, w_k, w_v = attention.in_proj_weight.chunk(3)
    b_q, b_k, b_v = attention.in_proj_bias.chunk(3)
    query = x[torch.arange(batch), read]
    q = (query @ w_q.T + b_q).view(batch, heads, 1, width // heads)
    k = (x @ w_k.T + b_k).view(batch, length, heads, width // heads).transpose(1, 2)
    v = (x @ w_v.T + b_v).view(batch, length, heads, width // heads).transpose(1, 2)
    mixed = nn.functional.scaled_dot_product_attention(q, k, v, attn_mask=~blocked[:, None, None, :])
    out = attention.out_proj(mixed.reshape(batch, width))
    y = layer.norm1(query + out)
    return layer.norm2(y + layer.linear2(layer.activation(layer.linear1(y))))


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
