// mcap_validate checks MCAP files with the official Go MCAP library (github.com/foxglove/mcap):
// every record parses, chunk and data CRCs match, every message refers to a known channel and
// schema, and the summary's statistics agree with the messages found. It prints one line per
// file and exits non-zero when any file fails.
package main

import (
	"errors"
	"fmt"
	"io"
	"os"

	"github.com/foxglove/mcap/go/mcap"
)

func check(path string) (string, error) {
	f, err := os.Open(path)
	if err != nil {
		return "", err
	}
	defer f.Close()
	lexer, err := mcap.NewLexer(f, &mcap.LexerOptions{
		SkipMagic: false, ValidateChunkCRCs: true, ComputeAttachmentCRCs: true,
		EmitChunks: false,
	})
	if err != nil {
		return "", err
	}
	schemas := map[uint16]bool{}
	channels := map[uint16]uint16{}
	var messages uint64
	var stats *mcap.Statistics
	sawFooter := false
	buf := make([]byte, 1024)
	for {
		token, data, err := lexer.Next(buf)
		if errors.Is(err, io.EOF) {
			break
		}
		if err != nil {
			return "", fmt.Errorf("record after %d messages: %w", messages, err)
		}
		if len(data) > len(buf) {
			buf = data
		}
		switch token {
		case mcap.TokenSchema:
			s, err := mcap.ParseSchema(data)
			if err != nil {
				return "", err
			}
			schemas[s.ID] = true
		case mcap.TokenChannel:
			c, err := mcap.ParseChannel(data)
			if err != nil {
				return "", err
			}
			if c.SchemaID != 0 && !schemas[c.SchemaID] {
				return "", fmt.Errorf("channel %d (%s) names unknown schema %d", c.ID, c.Topic, c.SchemaID)
			}
			channels[c.ID] = c.SchemaID
		case mcap.TokenMessage:
			m, err := mcap.ParseMessage(data)
			if err != nil {
				return "", err
			}
			if _, ok := channels[m.ChannelID]; !ok {
				return "", fmt.Errorf("message on unknown channel %d", m.ChannelID)
			}
			messages++
		case mcap.TokenStatistics:
			s, err := mcap.ParseStatistics(data)
			if err != nil {
				return "", err
			}
			stats = s
		case mcap.TokenFooter:
			sawFooter = true
		}
	}
	if !sawFooter {
		return "", fmt.Errorf("no footer: the file was not finalized")
	}
	if stats == nil {
		return "", fmt.Errorf("no statistics record in the summary")
	}
	if stats.MessageCount != messages {
		return "", fmt.Errorf("statistics say %d messages, the file has %d", stats.MessageCount, messages)
	}
	// the indexed reader must open the summary too
	if _, err := f.Seek(0, io.SeekStart); err != nil {
		return "", err
	}
	reader, err := mcap.NewReader(f)
	if err != nil {
		return "", err
	}
	info, err := reader.Info()
	if err != nil {
		return "", fmt.Errorf("summary: %w", err)
	}
	return fmt.Sprintf("%d messages, %d channels, %d schemas, %d chunks", messages,
		len(info.Channels), len(info.Schemas), len(info.ChunkIndexes)), nil
}

func main() {
	if len(os.Args) < 2 {
		fmt.Fprintln(os.Stderr, "usage: mcap_validate FILE.mcap...")
		os.Exit(2)
	}
	failed := false
	for _, path := range os.Args[1:] {
		summary, err := check(path)
		if err != nil {
			fmt.Printf("%s: INVALID: %v\n", path, err)
			failed = true
		} else {
			fmt.Printf("%s: ok: %s\n", path, summary)
		}
	}
	if failed {
		os.Exit(1)
	}
}
