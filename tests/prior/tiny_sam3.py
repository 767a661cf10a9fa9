"""Small randomly initialised SAM 3 models and a word-level tokenizer, built locally (no download)."""

from __future__ import annotations

from typing import Any

VOCAB = ["[PAD]", "[UNK]", "road", "parking", "lot", "building", "red", "green", "blue", "grass"]


def tiny_tokenizer() -> Any:
    """A word-level fast tokenizer over :data:`VOCAB`."""
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.WordLevel({w: i for i, w in enumerate(VOCAB)}, unk_token="[UNK]"))
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(tokenizer_object=tok, pad_token="[PAD]", unk_token="[UNK]")


def random_sam3(
    seed: int = 0,
    *,
    image_size: int = 56,
    hidden: int = 32,
    vit_layers: int = 2,
    heads: int = 2,
    detr_layers: int = 1,
    queries: int = 5,
) -> Any:
    """A ``Sam3Model`` of the real class with random weights (patch 14, FPN at 4x the patch grid)."""
    import torch
    from transformers import CLIPTextConfig, Sam3Config, Sam3Model, Sam3VisionConfig, Sam3ViTConfig

    h, ff = hidden, 2 * hidden
    side = image_size // 14 * 4
    vit = Sam3ViTConfig(
        hidden_size=h, intermediate_size=4 * h, num_hidden_layers=vit_layers, num_attention_heads=heads,
        image_size=image_size, patch_size=14, window_size=max(2, image_size // 42),
        global_attn_indexes=[vit_layers - 1], pretrain_image_size=image_size // 2,
    )  # fmt: skip
    sub = {"hidden_size": h, "num_attention_heads": heads, "intermediate_size": ff}
    cfg = Sam3Config(
        vision_config=Sam3VisionConfig(
            backbone_config=vit, fpn_hidden_size=h,
            backbone_feature_sizes=[[side, side], [side // 2, side // 2], [side // 4, side // 4]],
        ),
        text_config=CLIPTextConfig(
            vocab_size=len(VOCAB), hidden_size=h, intermediate_size=ff, num_hidden_layers=1,
            num_attention_heads=heads, projection_dim=h, max_position_embeddings=32,
            bos_token_id=0, eos_token_id=0, pad_token_id=0,
        ),
        geometry_encoder_config={**sub, "num_layers": 1},
        detr_encoder_config={**sub, "num_layers": detr_layers},
        detr_decoder_config={**sub, "num_layers": detr_layers, "num_queries": queries},
        mask_decoder_config={"hidden_size": h, "num_attention_heads": heads},
    )  # fmt: skip
    torch.manual_seed(seed)
    return Sam3Model(cfg).eval()


def tiny_sam3(seed: int = 0) -> Any:
    """A ~0.2 M-parameter Sam3Model, 56 px input."""
    return random_sam3(seed)
